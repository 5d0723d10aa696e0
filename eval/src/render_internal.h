// What render.cc (text, md, csv, json) and render_latex.cc share. Private to eval/src.
#pragma once

#include <string>

#include "imdial/eval/evaluate.h"

namespace imdial::eval::internal {

std::string fixed(double v, int digits);  // "%.*f"; "-" when not finite
std::string tau_str(double tau);          // "%g"
std::string rule_text(HitRule r);
std::string scoring_text(const Report& rep);  // the scoring settings line of every report

// The paper's Table 1 (with a GDH column when some method is named "...+GDH"), Table 3 when some
// method has rounds, and Table 4 when the report has ambiguity groups.
std::string render_latex(const Report& rep);

}  // namespace imdial::eval::internal
