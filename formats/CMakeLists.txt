# imdial_formats: the bottom layer. Depends only on third-party libraries.
add_library(imdial_formats
  src/atomic_file.cc
  src/box.cc
  src/error.cc
  src/hash.cc
  src/image.cc
  src/imdial_io.cc
  src/json.cc
  src/json_read.cc
  src/lines.cc
  src/ordered_pool.cc
  src/quantize.cc
  src/text.cc
)
target_include_directories(imdial_formats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)  # line_blocks.h parses on several threads
target_link_libraries(imdial_formats
  PUBLIC simdjson::simdjson Threads::Threads
  PRIVATE OpenSSL::Crypto ${OpenCV_LIBS})
target_include_directories(imdial_formats SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
