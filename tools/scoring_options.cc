#include "scoring_options.h"

namespace imdial::tools {

void add_iou_option(CLI::App& app, std::string& text, eval::IouArithmetic current) {
  app.add_option("--iou", text,
                 choices_help("IoU arithmetic of every hit: float32 (default; the reference's float32 tensors: exact "
                              "ties hit) or double",
                              current, eval::parse_iou_arithmetic))
      ->check(CLI::IsMember({"float32", "double"}));
}

int apply_iou_option(const CLI::App& app, const std::string& text, eval::IouArithmetic& field) {
  return parse_if_given(app, "--iou", text, eval::parse_iou_arithmetic, field);
}

}  // namespace imdial::tools
