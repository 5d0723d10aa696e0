imdial_test(test_grasp pcd_test.cc og_test.cc synth_test.cc fill_test.cc replay_test.cc og_rule_test.cc)
target_link_libraries(test_grasp PRIVATE imdial_grasp)
