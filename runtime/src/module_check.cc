// imdial module-check: the checks, pure functions of what a module answered, and the report's text.
#include "imdial/runtime/module_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "imdial/formats/json.h"

namespace imdial::runtime {
namespace {

// A score for reading: 4 significant digits.
std::string score_text(double s) {
  if (std::isnan(s)) return "NaN";
  if (std::isinf(s)) return s < 0 ? "-inf (null)" : "+inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", s);
  return buf;
}

std::string box_text(const Box& b) {
  if (!std::isfinite(b.x1) || !std::isfinite(b.y1) || !std::isfinite(b.x2) || !std::isfinite(b.y2)) return "[non-finite]";
  return "[" + to_string(b) + "]";
}

std::string plural(std::size_t n, std::string_view word) {
  return std::to_string(n) + " " + std::string(word) + (n == 1 ? "" : "s");
}
std::string n_boxes(std::size_t n) { return std::to_string(n) + (n == 1 ? " box" : " boxes"); }

CheckFinding ok(std::string check, std::string message) { return {std::move(check), CheckStatus::kOk, std::move(message), {}}; }
CheckFinding failed(std::string check, std::string message) {
  return {std::move(check), CheckStatus::kFailed, std::move(message), {}};
}

// "first problem" or "first problem (and N more)".
std::string first_of(const std::vector<std::string>& problems) {
  std::string s = problems.front();
  if (problems.size() > 1) s += " (and " + std::to_string(problems.size() - 1) + " more)";
  return s;
}

// The problems of one list of scores, each naming its index.
std::vector<std::string> score_problems(const std::vector<double>& scores) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const double s = scores[i];
    const std::string at = "scores[" + std::to_string(i) + "]";
    if (std::isnan(s)) out.push_back(at + " is NaN, not a log-probability");
    else if (s > 0) out.push_back(at + " = " + score_text(s) + " is above 0, not a log-probability");
  }
  return out;
}

std::string score_range(const std::vector<double>& scores) {
  if (scores.empty()) return "";
  double lo = scores[0], hi = scores[0];
  for (double s : scores) lo = std::min(lo, s), hi = std::max(hi, s);
  return " (" + score_text(lo) + (lo == hi ? "" : " to " + score_text(hi)) + ")";
}

}  // namespace

std::string_view to_string(CheckStatus status) {
  switch (status) {
    case CheckStatus::kOk: return "ok";
    case CheckStatus::kWarning: return "warn";
    case CheckStatus::kFailed: return "FAIL";
    case CheckStatus::kSkipped: return "skip";
  }
  return "?";
}

std::size_t ModuleCheckReport::count(CheckStatus status) const {
  return static_cast<std::size_t>(std::count_if(findings.begin(), findings.end(), [&](const CheckFinding& f) { return f.status == status; }));
}

CheckScene module_check_scene(Size size) {
  const Size laid_out{640, 480};
  const std::pair<Box, const char*> regions[] = {{{60, 180, 140, 330}, "coke can"},
                                                 {{200, 150, 270, 330}, "water bottle"},
                                                 {{330, 200, 420, 330}, "juice box"},
                                                 {{470, 260, 600, 330}, "banana"}};
  CheckScene c;
  c.scene.id = "module-check";
  c.scene.size = size;
  for (const auto& [box, category] : regions) c.scene.regions.push_back({rescale(box, laid_out, size), category});
  c.initial.utterance = "I am thirsty";
  c.answered = c.initial;
  c.answered.turns.push_back({"Do you want the coke can?", "No, I want the water bottle."});
  return c;
}

CheckFinding check_handshake(const Handshake& h) {
  std::vector<std::string> unknown;
  for (const std::string& f : h.features)
    if (f != kFeatureQuestionFrom && f != kFeatureProposeVgScores) unknown.push_back("'" + f + "'");
  std::string modules;
  for (const std::string& m : h.modules) modules += (modules.empty() ? "" : " ") + m;
  std::string features;
  for (const std::string& f : h.features) features += (features.empty() ? "" : " ") + f;
  std::string message = "protocol " + std::to_string(h.protocol) + ", modules " + modules + ", score " + h.score +
                        (h.name.empty() ? std::string(", no name") : ", name '" + h.name + "'") +
                        ", features: " + (features.empty() ? "none" : features);
  if (!unknown.empty()) {
    std::string list;
    for (const auto& u : unknown) list += (list.empty() ? "" : ", ") + u;
    return {"handshake", CheckStatus::kWarning,
            message + "; unknown to this runtime, so never used: " + list + " (known: " + std::string(kFeatureQuestionFrom) +
                ", " + std::string(kFeatureProposeVgScores) + ")",
            {}};
  }
  return ok("handshake", message);
}

CheckFinding check_scores(std::string check, const std::vector<double>& scores, std::size_t boxes) {
  if (scores.size() != boxes)
    return failed(std::move(check), plural(scores.size(), "score") + " for " + n_boxes(boxes));
  if (auto problems = score_problems(scores); !problems.empty()) return failed(std::move(check), first_of(problems));
  return ok(std::move(check), plural(scores.size(), "score") + ", one per box, all log-probabilities" + score_range(scores));
}

CheckFinding check_proposals(std::string check, const ModuleResult& result, Size image) {
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < result.boxes.size(); ++i) {
    const Box& b = result.boxes[i];
    const std::string at = "boxes[" + std::to_string(i) + "] " + box_text(b);
    if (b.x1 > b.x2 || b.y1 > b.y2) problems.push_back(at + " is inverted (" + (b.x1 > b.x2 ? "x1 > x2" : "y1 > y2") + ")");
    else if (!b.proper()) problems.push_back(at + " is empty (" + (b.x1 == b.x2 ? "x1 = x2" : "y1 = y2") + ")");
    if (!(b.x1 >= 0 && b.y1 >= 0 && b.x2 <= image.width && b.y2 <= image.height))
      problems.push_back(at + " reaches outside the " + std::to_string(image.width) + "x" + std::to_string(image.height) + " image");
  }
  if (result.scores.size() != result.boxes.size())
    problems.push_back(n_boxes(result.boxes.size()) + " but " + plural(result.scores.size(), "score"));
  for (auto& p : score_problems(result.scores)) problems.push_back(std::move(p));
  if (!problems.empty()) return failed(std::move(check), first_of(problems));
  if (result.boxes.empty()) return {std::move(check), CheckStatus::kWarning, "no boxes: the dialogue would get no candidates", {}};
  return ok(std::move(check), n_boxes(result.boxes.size()) + " inside the " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                  " image, one score each" + score_range(result.scores));
}

CheckFinding check_questions(std::string check, const ModuleResult& result, std::size_t boxes) {
  if (result.questions.size() != boxes)
    return failed(std::move(check), plural(result.questions.size(), "question") + " for " + n_boxes(boxes));
  for (std::size_t i = 0; i < result.questions.size(); ++i)
    if (result.questions[i].find_first_not_of(" \t\r\n") == std::string::npos)
      return failed(std::move(check), "questions[" + std::to_string(i) + "] is empty");
  return ok(std::move(check), plural(boxes, "question") + ", one per box" +
                                  (boxes ? ", e.g. \"" + result.questions.front() + "\"" : std::string()));
}

std::optional<ScoreMismatch> first_mismatch(const std::vector<double>& a, const std::vector<double>& b, double tolerance) {
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    if (i >= a.size()) return ScoreMismatch{i, std::nullopt, b[i]};
    if (i >= b.size()) return ScoreMismatch{i, a[i], std::nullopt};
    const bool same = a[i] == b[i] || std::fabs(a[i] - b[i]) <= tolerance;  // == first: -inf equals -inf
    if (!same) return ScoreMismatch{i, a[i], b[i]};
  }
  return std::nullopt;
}

std::string describe_mismatch(const ScoreMismatch& m, std::string_view a_name, std::string_view b_name, double tolerance) {
  auto side = [](const std::optional<double>& v) { return v ? score_text(*v) : std::string("nothing"); };
  std::string s = "box " + std::to_string(m.index) + ": " + std::string(a_name) + " " + side(m.a) + ", " + std::string(b_name) +
                  " " + side(m.b);
  if (m.a && m.b && std::isfinite(*m.a) && std::isfinite(*m.b)) s += " (differ by " + score_text(std::fabs(*m.a - *m.b)) + ")";
  return s + ", beyond --tolerance " + score_text(tolerance);
}

CheckFinding check_propose_scores(const ModuleResult& proposed, const std::vector<double>& scored, double tolerance, bool declared) {
  const std::string feature(kFeatureProposeVgScores);
  const std::string boxes = n_boxes(proposed.boxes.size());
  const auto m = first_mismatch(proposed.scores, scored, tolerance);
  if (!m)
    return ok("propose-scores", "propose's scores are score's for the same " + boxes + " (within " + score_text(tolerance) + ")" +
                                    (declared ? ", as the handshake declares (" + feature + ")" : ""));
  const std::string what = "propose's scores are not score's for the same " + boxes + ": " +
                           describe_mismatch(*m, "propose says", "score says", tolerance);
  if (declared) return failed("propose-scores", what + "; the handshake declares " + feature);
  return {"propose-scores", CheckStatus::kWarning,
          what + " (informational: the handshake does not declare " + feature +
              "; imdial run rescores the proposals of --method silent and gdh with score calls, but "
              "--strategy top and infogain rank new candidates by them)",
          {}};
}

CheckFinding fault_finding(std::string check, const Error& error, const Fault& fault) {
  std::string message = error.field.empty() ? error.message : error.field + ": " + error.message;
  return {std::move(check), CheckStatus::kFailed, std::move(message), std::string(to_string(fault.kind))};
}

std::string format_finding(const CheckFinding& f) {
  std::string status(to_string(f.status));
  status.resize(6, ' ');
  return status + f.check + ": " + f.message;
}

std::string format_summary(const ModuleCheckReport& r) {
  const std::size_t n = r.findings.size(), failed_n = r.count(CheckStatus::kFailed);
  std::string counts = plural(r.count(CheckStatus::kOk), "check") + " ok, " + plural(r.count(CheckStatus::kWarning), "warning") +
                       ", " + std::to_string(r.count(CheckStatus::kSkipped)) + " skipped";
  if (r.conforms()) return r.modules + " conforms to protocol " + std::to_string(kProtocolVersion) + ": " + counts;
  std::string names;
  for (const CheckFinding& f : r.findings)
    if (f.status == CheckStatus::kFailed) names += (names.empty() ? "" : ", ") + f.check;
  return r.modules + " does not conform to protocol " + std::to_string(kProtocolVersion) + ": " + std::to_string(failed_n) +
         " of " + std::to_string(n) + " checks failed (" + names + "); " + counts;
}

std::string format_report_json(const ModuleCheckReport& r) {
  JsonWriter w;
  w.begin_object().key("modules").value(r.modules).key("protocol").value(kProtocolVersion).key("conforms").value(r.conforms());
  auto name = [](CheckStatus s) {
    switch (s) {
      case CheckStatus::kOk: return "ok";
      case CheckStatus::kWarning: return "warning";
      case CheckStatus::kFailed: return "failed";
      case CheckStatus::kSkipped: return "skipped";
    }
    return "?";
  };
  w.key("counts").begin_object();
  for (CheckStatus s : {CheckStatus::kOk, CheckStatus::kWarning, CheckStatus::kFailed, CheckStatus::kSkipped})
    w.key(name(s)).value(static_cast<std::int64_t>(r.count(s)));
  w.end_object().key("checks").begin_array();
  for (const CheckFinding& f : r.findings) {
    w.begin_object().key("check").value(f.check).key("status").value(name(f.status)).key("message").value(f.message);
    if (!f.fault.empty()) w.key("fault").value(f.fault);
    w.end_object();
  }
  w.end_array().end_object();
  return w.take();
}

}  // namespace imdial::runtime
