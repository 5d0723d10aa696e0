# End-to-end tests: run the real imdial binary and check stdout, stderr and the exit code.
imdial_test(test_cli cli_test.cc bad_inputs_test.cc demo_test.cc crash_safety_test.cc)
target_link_libraries(test_cli PRIVATE imdial_formats)
target_link_libraries(test_cli PRIVATE ${OpenCV_LIBS})
target_include_directories(test_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
