# imdial_runtime: Algorithm 1 of the PROGrasp paper (pragmatic inference), module backends
# (process protocol, recorded, built-in baseline), simulated and human users.
# Depends on imdial_formats and imdial_eval (every hit and upper bound it counts is eval's
# score.h); the sweep plot and run --draw draw through formats' chart.h and drawing.h.
imdial_library(runtime
  src/modules.cc
  src/wire.cc
  src/process.cc
  src/module_check.cc
  src/module_check_driver.cc
  src/server.cc
  src/recorded.cc
  src/baseline.cc
  src/synthetic.cc
  src/users.cc
  src/pragmatic.cc
  src/question_strategy.cc
  src/dialogue.cc
  src/run.cc
  src/draw.cc
  src/sweep.cc
  src/sweep_plot.cc
)
# eval is public: DialogueOptions holds its IoU arithmetic (eval/score.h).
target_link_libraries(imdial_runtime PUBLIC imdial_formats imdial_eval PRIVATE opencv_core opencv_imgproc)
target_include_directories(imdial_runtime SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
