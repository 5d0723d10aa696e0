# One test target per converter family.
imdial_test(test_prograsp prograsp_test.cc dataset_formats_test.cc coco_test.cc)
target_link_libraries(test_prograsp PRIVATE imdial_converters)
# imdial export: goldens, round trips, streaming; export_cli_test runs the real binary.
imdial_test(test_export export_test.cc export_prompts_test.cc export_cli_test.cc)
target_link_libraries(test_export PRIVATE imdial_converters)
# Label Studio: ingest, the generic boxes layer, tasks back out (the CLI tests run the binary);
# the export splitter and assembly of one dialogue, on their own.
imdial_test(test_labelstudio labelstudio_test.cc labelstudio_reading_test.cc labelstudio_boxes_test.cc labelstudio_tasks_test.cc
            labelstudio_split_test.cc labelstudio_assemble_test.cc)
target_link_libraries(test_labelstudio PRIVATE imdial_converters ${OpenCV_LIBS})
target_include_directories(test_labelstudio SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
