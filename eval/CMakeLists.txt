# imdial_eval: the evaluator (metrics, intervals, reports, viz). Depends on imdial_formats (its
# drawing.h draws the viz pictures; OpenCV imgproc here only resizes the scene images).
add_library(imdial_eval
  src/evaluate.cc
  src/evaluator.cc
  src/predictions.cc
  src/grasps.cc
  src/render.cc
  src/render_latex.cc
  src/run_eval.cc
  src/score.cc
  src/stats.cc
  src/viz.cc
)
target_include_directories(imdial_eval PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(imdial_eval PROPERTIES EXPORT_NAME eval)  # imdial::eval in the CMake package
target_link_libraries(imdial_eval PUBLIC imdial_formats PRIVATE opencv_core opencv_imgproc)
target_include_directories(imdial_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
