imdial_test(test_formats
  box_test.cc
  quantize_test.cc
  json_test.cc
  imdial_io_test.cc
  imdial_reader_test.cc
  atomic_file_test.cc
  input_file_test.cc
  media_paths_test.cc
  install_layout_test.cc
  hash_test.cc
  lines_test.cc
  chart_test.cc
  drawing_test.cc
  union_find_test.cc
  category_list_test.cc
)
target_link_libraries(test_formats PRIVATE imdial_formats)
