#include "imdial/eval/evaluate.h"

#include <algorithm>
#include <limits>

#include "evaluator.h"

namespace imdial::eval {

using internal::Evaluator;
using internal::format_tau;

Result<ReportFormat> parse_report_format(std::string_view text) {
  if (text == "text") return ReportFormat::kText;
  if (text == "md" || text == "markdown") return ReportFormat::kMarkdown;
  if (text == "csv") return ReportFormat::kCsv;
  if (text == "json") return ReportFormat::kJson;
  if (text == "latex" || text == "tex") return ReportFormat::kLatex;
  return make_error("unknown report format '" + std::string(text) + "' (text, md, csv, json, latex)", "--format");
}

Status EvalOptions::check() const {
  if (thresholds.empty()) return make_error("at least one threshold is needed", "--thresholds");
  if (thresholds.size() > PredictionScore::kMaxThresholds)
    return make_error("at most " + std::to_string(PredictionScore::kMaxThresholds) + " thresholds", "--thresholds");
  for (double t : thresholds)
    if (!(t > 0 && t <= 1)) return make_error("threshold " + format_tau(t) + " is not in (0, 1]", "--thresholds");
  for (const std::string& b : by)
    if (b != "split" && b != "category" && b != "ambiguity" && b != "method")
      return make_error("unknown breakdown '" + b + "' (split, category, ambiguity, method)", "--by");
  if (bootstrap < 0) return make_error("must not be negative", "--bootstrap");
  if (!compare.empty() && (compare.size() != 2 || compare[0] == compare[1]))
    return make_error("needs two different method names A,B", "--compare");
  if (!(viz_tau > 0 && viz_tau <= 1)) return make_error("must be in (0, 1]", "--viz-tau");
  if (!roots.images.empty() && viz_dir.empty())
    return make_error("only --viz opens the images: give --viz DIR, or leave --image-root out", "--image-root");
  if (!labels.empty() && labels.size() != predictions.size())
    return make_error(std::to_string(labels.size()) + " labels for " + std::to_string(predictions.size()) +
                          " predictions files (one each)",
                      "--labels");
  if (!grasps.empty() && grasps.size() != predictions.size())
    return make_error(std::to_string(grasps.size()) + " grasps files for " + std::to_string(predictions.size()) +
                          " predictions files (one each, in the same order)",
                      "--grasps");
  if (!grasps.empty() && std::find(thresholds.begin(), thresholds.end(), internal::kGraspTau) == thresholds.end())
    return make_error("grasp success counts hits at 0.5: 0.5 must be one of --thresholds", "--grasps");
  for (const std::string& l : labels)
    if (l.empty()) return make_error("a label must not be empty", "--labels");
  return {};
}

double Count::rate() const {
  return n > 0 ? static_cast<double>(k) / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}

const GroupRow* Report::find(std::string_view method, std::string_view split, std::string_view category,
                             std::string_view ambiguity) const {
  for (const GroupRow& r : rows)
    if (r.method == method && r.split == split && r.category == category && r.ambiguity == ambiguity) return &r;
  return nullptr;
}

ExitCode report_exit_code(const Report& report) {
  return report.missing.empty() && report.errors.empty() ? ExitCode::kOk : ExitCode::kFindings;
}

EvalResult evaluate(const std::vector<Record>& records, const std::vector<Prediction>& predictions,
                    const EvalOptions& o, std::vector<Error> malformed) {
  EvalResult result;
  if (auto s = o.check(); !s) {
    result.errors.push_back(s.error());
    return result;
  }
  std::vector<internal::Target> targets;
  targets.reserve(records.size());
  for (const Record& r : records) {
    if (r.target < 0 || static_cast<std::size_t>(r.target) >= r.regions.size()) {
      result.errors.push_back(make_error("record '" + r.id + "' has no target region", "target"));
      return result;
    }
    targets.push_back(internal::target_of(r));
  }
  std::set<std::string> outside;
  Evaluator ev(internal::select_targets(std::move(targets), o, outside), o);
  ev.set_outside(std::move(outside));
  for (std::size_t f = 0; f < o.grasps.size(); ++f) ev.add_grasps_file(f, o.grasps[f]);
  for (Error& e : malformed) ev.add_malformed(std::move(e));
  std::size_t hint = 0;
  for (const Prediction& p : predictions) ev.place(ev.prepare(p, hint), p.file);
  return ev.finish(internal::file_names(o));
}


}  // namespace imdial::eval
