// imdial eval: predictions (or runtime traces) against an IM-Dial dataset -> the paper's metrics
// with counts and intervals, broken down by method, split and target category, plus paired
// comparisons of two methods. Metric definitions and decisions: eval/README.md; the input format:
// eval/PREDICTIONS.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/eval/predictions.h"
#include "imdial/eval/score.h"
#include "imdial/eval/stats.h"
#include "imdial/formats/error.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/record.h"

namespace imdial::eval {

enum class ReportFormat { kText, kMarkdown, kCsv, kJson, kLatex };
Result<ReportFormat> parse_report_format(std::string_view text);

struct EvalOptions {
  std::vector<std::filesystem::path> predictions;  // files (JSON Lines)
  std::filesystem::path dataset;                   // the IM-Dial file the ids refer to
  std::vector<double> thresholds = {0.5, 0.9};     // tau values, each in (0, 1]
  // Breakdowns besides the per-method totals: any of "split", "category", "ambiguity" (the
  // record's initial candidates R_0: "ambiguous" when |R_0| >= 2, else "non-ambiguous"), "method"
  // (methods are always reported separately, so "method" adds nothing).
  std::vector<std::string> by;
  std::string method;            // method name for lines without one (default: the file name)
  // One name per predictions file, given to every line of that file in place of its "method"
  // (e.g. three PROGrasp runs with different strategies); empty = keep the lines' names.
  std::vector<std::string> labels;
  int bootstrap = 0;             // resamples for percentile intervals; 0 = off
  std::uint64_t seed = 7;
  std::vector<std::string> compare;  // {A, B}; empty = the two methods when there are exactly two
  // When a dialogue ends for communicative efficiency: the first prediction that hits r* at
  // IoU 0.5 under this rule (kPaper: IoU > 0.5, the paper's text; kReference: the reference code).
  HitRule efficiency = kDefaultEfficiencyRule;
  // How IoU is computed for every hit (Acc@tau, upper bound, efficiency): the reference's float32
  // by default; kDouble is --iou double.
  IouArithmetic iou = kDefaultIouArithmetic;
  // `imdial replay -o` outputs (GRASPS.jsonl), one per predictions file, in the same order: the
  // grasp outcome of each dialogue, joined by id (grasp success, eval/README.md "Table 4").
  std::vector<std::filesystem::path> grasps;
  bool lenient = false;          // malformed lines count as missing instead of failing the run
  // --where / --ids (the command computes the ids): only these records of the dataset are scored;
  // predictions of its other records are counted (a note) and ignored; ids in no record stay errors.
  std::optional<std::set<std::string>> selected;
  std::filesystem::path viz_dir; // --viz DIR; empty = none
  MediaRoots roots;              // --image-root: where --viz finds the images
  double viz_tau = 0.5;          // the threshold that decides "failure" in the viz index
  Status check() const;
};

struct Count {
  std::int64_t k = 0;  // dialogues that hit
  std::int64_t n = 0;  // dialogues evaluated
  Interval wilson;
  std::optional<Interval> bootstrap;
  double rate() const;  // k / n; NaN when n = 0
};

struct Efficiency {
  std::int64_t n = 0;   // dialogues with rounds (plus missing ones, counted as T)
  double mean = 0;      // average interactions, 1..T; NaN when n = 0
  Interval normal;      // mean +- z * sd / sqrt(n)
  std::optional<Interval> bootstrap;
  std::vector<std::int64_t> histogram;  // [k - 1] = dialogues that ended after k interactions
};

// Grasp success of a group (--grasps): dialogues whose final box hits r* at 0.5 and whose replay
// line says the grasp was planned ("failure": "none").
struct GraspSuccess {
  Count success;              // k: hit at 0.5 and graspable; n: dialogues in the group
  std::int64_t graspable = 0; // replay lines with "failure": "none", hit or not
  std::int64_t no_line = 0;   // dialogues with a prediction but no replay line (failures)
};

// The --by ambiguity groups (the record's |R_0| >= 2 or not).
inline constexpr std::string_view kAmbiguous = "ambiguous";
inline constexpr std::string_view kNonAmbiguous = "non-ambiguous";

struct GroupRow {
  std::string dimension = "all";  // "all", "split", "category" or "ambiguity"
  std::string method;
  std::string split = "all";
  std::string category = "all";
  std::string ambiguity = "all";  // "all", kAmbiguous or kNonAmbiguous
  std::int64_t n = 0;        // dialogues in the group
  std::int64_t missing = 0;  // of which without a (valid) prediction
  std::vector<Count> acc;    // one per threshold
  // upper[t - 1][i]: some candidate after t rounds hits at thresholds[i]; empty when the method
  // has no rounds.
  std::vector<std::vector<Count>> upper;
  std::optional<Efficiency> efficiency;  // when the method has rounds
  std::optional<GraspSuccess> grasp;     // with --grasps
};

struct Comparison {
  std::string method_a, method_b;
  std::string split = "all";
  double tau = 0.5;
  std::int64_t n = 0;            // paired dialogues
  std::int64_t a_hits = 0, b_hits = 0;
  std::int64_t a_only = 0;       // A hit, B missed (McNemar's b)
  std::int64_t b_only = 0;       // B hit, A missed (McNemar's c)
  double difference = 0;         // acc(A) - acc(B)
  double mcnemar_p = 1;          // exact, two-sided
  std::optional<BootstrapResult> bootstrap;  // paired bootstrap of the difference
};

struct MissingPrediction {
  std::string method;
  std::string id;
  std::string split;
  std::string reason;  // "no prediction" or the error of its malformed line
};

struct Report {
  std::string dataset;
  std::vector<std::string> files;
  std::int64_t records = 0;
  std::vector<std::string> methods;               // in order of first appearance
  std::vector<std::string> method_settings;       // settings JSON of the first line that had one, per method
  std::vector<double> thresholds;
  int bootstrap = 0;
  std::uint64_t seed = 7;
  HitRule efficiency = kDefaultEfficiencyRule;
  IouArithmetic iou = kDefaultIouArithmetic;
  std::vector<GroupRow> rows;  // per method: "all" first, then each breakdown
  std::vector<Comparison> comparisons;
  std::vector<MissingPrediction> missing;
  std::vector<std::string> errors;   // malformed lines kept in lenient mode
  std::vector<std::string> notes;    // e.g. splits not evaluated for a method

  const GroupRow* find(std::string_view method, std::string_view split = "all",
                       std::string_view category = "all", std::string_view ambiguity = "all") const;
};

// In memory: `predictions` against `records`. Input errors (unknown ids, duplicate lines, bad
// options) are all returned together. `malformed` are lines that failed to parse (from
// read_predictions): without options.lenient they are input errors; with it they are listed in
// Report::errors and their dialogues simply count as missing.
struct EvalResult {
  std::optional<Report> report;
  std::vector<Error> errors;  // input errors: when not empty and not lenient, there is no report
};
EvalResult evaluate(const std::vector<Record>& records, const std::vector<Prediction>& predictions,
                    const EvalOptions& options, std::vector<Error> malformed = {});

// Reads the dataset and prediction files, evaluates, and writes the --viz folder when asked.
EvalResult run_eval(const EvalOptions& options);

// The report as text (aligned tables), md, csv (one tidy row per number), json, or latex (the
// paper's Table 1 and Table 3, and Table 4 with --by ambiguity).
std::string render_report(const Report& report, ReportFormat format);

// 0 ok, 1 when predictions were missing or malformed (lenient).
ExitCode report_exit_code(const Report& report);

}  // namespace imdial::eval
