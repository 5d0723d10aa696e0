# imdial_formats: the bottom layer. Depends only on third-party libraries.
imdial_library(formats
  src/atomic_file.cc
  src/input_file.cc
  src/install_layout.cc
  src/box.cc
  src/category_list.cc
  src/chart.cc
  src/drawing.cc
  src/error.cc
  src/hash.cc
  src/image.cc
  src/image_codecs.cc
  src/imdial_io.cc
  src/imdial_reader.cc
  src/json.cc
  src/json_read.cc
  src/labelstudio_reference.cc
  src/lines.cc
  src/media_paths.cc
  src/ordered_pool.cc
  src/quantize.cc
  src/raster.cc
  src/record.cc
  src/text.cc
  src/words.cc
)
find_package(Threads REQUIRED)  # line_blocks.h parses on several threads
target_link_libraries(imdial_formats
  PUBLIC simdjson::simdjson Threads::Threads opencv_core ${CMAKE_DL_LIBS}
  PRIVATE OpenSSL::Crypto opencv_imgproc)  # imgproc draws the charts and the scene pictures
target_include_directories(imdial_formats SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
if(IMDIAL_SANITIZE)  # a program linking the sanitized archives (the CMake package) needs the runtimes
  target_link_options(imdial_formats INTERFACE -fsanitize=address,undefined)
endif()

# OpenCV's codecs, in a module opened on first use (image_codecs.h says why). No library links
# opencv_imgcodecs; a direct cv::imread in one fails to link.
add_library(imdial_image_codecs MODULE src/image_codecs_module.cc)
target_link_libraries(imdial_image_codecs PRIVATE opencv_imgcodecs opencv_core)
target_include_directories(imdial_image_codecs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(imdial_image_codecs PROPERTIES CXX_VISIBILITY_PRESET hidden)
add_dependencies(imdial_formats imdial_image_codecs)
# Built where it is installed, relative to the build folder (LIBDIR/imdial), so the program finds
# it the same way in both (install_layout.h); only the relative names are compiled in.
set_target_properties(imdial_image_codecs PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/imdial")
install(TARGETS imdial_image_codecs LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}/imdial")
set_source_files_properties(src/install_layout.cc PROPERTIES COMPILE_DEFINITIONS
  "IMDIAL_INSTALL_DATADIR=\"${CMAKE_INSTALL_DATADIR}\";IMDIAL_INSTALL_LIBDIR=\"${CMAKE_INSTALL_LIBDIR}\";IMDIAL_IMAGE_CODECS_FILE=\"$<TARGET_FILE_NAME:imdial_image_codecs>\"")
