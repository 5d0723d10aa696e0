# The runtime: backends (process via the real module server, recorded, baseline), users, Algorithm 1.
imdial_test(test_runtime baseline_test.cc users_test.cc dialogue_test.cc protocol_test.cc recorded_test.cc cli_test.cc sweep_test.cc
             sweep_plot_test.cc module_check_test.cc module_check_cli_test.cc)
target_link_libraries(test_runtime PRIVATE imdial_runtime ${OpenCV_LIBS})  # sweep_plot_test reads the PNG
target_include_directories(test_runtime SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# module_check_cli_test runs the small Python module servers of tests/data/module-check/.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
target_compile_definitions(test_runtime PRIVATE IMDIAL_PYTHON="${Python3_EXECUTABLE}")
