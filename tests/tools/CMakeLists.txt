# End-to-end tests: run the real imdial binary and check stdout, stderr and the exit code.
imdial_test(test_cli cli_test.cc bad_inputs_test.cc edges_test.cc demo_test.cc crash_safety_test.cc paper_tables_test.cc)
target_link_libraries(test_cli PRIVATE imdial_formats)
target_link_libraries(test_cli PRIVATE ${OpenCV_LIBS})
target_include_directories(test_cli SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# What the commands share (tools/cli.h), without the binary: help defaults, choices, numbers.
imdial_test(test_tools_cli cli_helpers_test.cc)
target_link_libraries(test_tools_cli PRIVATE imdial_cli)

# Start-up stays light: every command pays for the shared libraries the binary needs. OpenCV's
# codecs (GDAL, GDCM, ...: ~120 libraries, 0.13 s) load on first use from a module, and PCL's
# segmentation/features/filters/io are not linked at all (grasp/src/og.cc, grasp/src/pcd.cc).
# (Not in the sanitizer build, which takes SACSegmentation from pcl_segmentation: grasp/src/og.cc.)
if(NOT IMDIAL_SANITIZE)
  add_test(NAME imdial_startup_libraries
    COMMAND sh -c "readelf -d \"$1\" | grep NEEDED > /dev/null && ! readelf -d \"$1\" | grep -E 'NEEDED.*(opencv_imgcodecs|pcl_(segmentation|features|filters|io))'"
            _ $<TARGET_FILE:imdial>)
endif()

# The binary's malloc is the one configured (tools/CMakeLists.txt, IMDIAL_ALLOCATOR).
if(IMDIAL_BINARY_ALLOCATOR STREQUAL "jemalloc")
  add_test(NAME imdial_links_jemalloc
    COMMAND sh -c "readelf -d \"$1\" | grep -q 'NEEDED.*libjemalloc' && \"$1\" --version | grep -q 'malloc: jemalloc'"
            _ $<TARGET_FILE:imdial>)
endif()
