# imdial_validators: the rule catalogue, `validate`, `split` and `stats`.
# Depends on imdial_formats and imdial_eval (target-unreachable uses eval's hit rule), and on
# OpenCV: img_hash for near-duplicate images, the imgcodecs header for its IMREAD_* flags (img_hash
# is opencv_contrib, Debian libopencv-contrib-dev). The charts are formats' chart.h.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs img_hash)
# --where's `matches` and `contains` (src/select.cc): RE2 (Debian libre2-dev), linear time with no
# recursion, so a user's pattern on a long text can neither crash nor hang a command.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMDIAL_RE2 REQUIRED IMPORTED_TARGET GLOBAL re2)
imdial_library(validators
  src/dataset.cc
  src/dataset_ops.cc
  src/diff.cc
  src/lexicon.cc
  src/rules.cc
  src/select.cc
  src/split.cc
  src/stats.cc
  src/validate.cc
)
target_link_libraries(imdial_validators
  PUBLIC imdial_formats
  PRIVATE imdial_eval opencv_core opencv_img_hash PkgConfig::IMDIAL_RE2)
target_include_directories(imdial_validators SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
