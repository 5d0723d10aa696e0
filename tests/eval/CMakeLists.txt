imdial_test(test_eval
  metrics_test.cc
  score_test.cc
  stats_test.cc
  predictions_test.cc
  report_test.cc
  viz_test.cc
  cli_test.cc
  run_eval_test.cc
  grasps_test.cc
)
target_link_libraries(test_eval PRIVATE imdial_eval ${OpenCV_LIBS})
target_include_directories(test_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
