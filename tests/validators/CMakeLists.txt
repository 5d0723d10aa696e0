# The validators: every rule tripped and passed, split invariants, stats and charts, and the
# imdial validate / split / stats commands end to end.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
imdial_test(test_validators rules_test.cc lexicon_test.cc split_test.cc stats_test.cc cli_test.cc select_test.cc)
target_link_libraries(test_validators PRIVATE imdial_validators opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(test_validators SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
