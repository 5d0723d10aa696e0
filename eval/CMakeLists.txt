# imdial_eval: the evaluator (metrics, intervals, reports, viz). Depends on imdial_formats (its
# drawing.h draws the viz pictures; OpenCV imgproc here only resizes the scene images).
imdial_library(eval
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
target_link_libraries(imdial_eval PUBLIC imdial_formats PRIVATE opencv_core opencv_imgproc)
target_include_directories(imdial_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
