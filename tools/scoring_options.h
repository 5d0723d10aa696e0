// The scoring option that imdial eval, run and sweep share: --iou, the arithmetic of every hit
// (eval/score.h, IouArithmetic).
#pragma once

#include <string>

#include "cli.h"
#include "imdial/eval/score.h"

namespace imdial::tools {

// --iou float32|double, taken as text; `current` is the default the help marks.
void add_iou_option(CLI::App& app, std::string& text, eval::IouArithmetic current);

// After parsing: --iou (when given) into `field`. Returns -1 to carry on, else the exit code.
int apply_iou_option(const CLI::App& app, const std::string& text, eval::IouArithmetic& field);

}  // namespace imdial::tools
