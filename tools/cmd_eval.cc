// imdial eval: predictions or runtime traces against an IM-Dial dataset -> metrics report.
#include <algorithm>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "scoring_options.h"
#include "selection_options.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/install_layout.h"
#include "imdial/eval/evaluate.h"
#include "imdial/formats/atomic_file.h"

namespace imdial::tools {

int run_eval(int argc, char** argv) {
  eval::EvalOptions o;
  std::vector<std::string> files;
  std::string format = "text";  // the report's format has no options struct: this is its default
  std::string efficiency, iou;
  CommandApp app("eval",
                 "Score predictions (eval/PREDICTIONS.md; runtime traces are valid predictions) against an "
                 "IM-Dial dataset: Acc@tau, upper bound per round count, communicative efficiency, with counts, "
                 "95% intervals and a paired comparison of two methods.");
  app.add_option("predictions", files, "prediction / trace files (JSON Lines)")->required();
  app.add_option("--dataset", o.dataset, "the IM-Dial dataset the ids refer to")->required();
  add_option_with_default(app, "--thresholds", o.thresholds, "IoU thresholds tau, comma-separated (default {})")->delimiter(',');
  app.add_option("--format", format, choices_help("text (default), md, csv, json or latex (the paper's Tables 1 and 3; 4 with --by ambiguity)", format))
      ->check(CLI::IsMember({"text", "md", "markdown", "csv", "json", "latex", "tex"}));
  app.add_option("--by", o.by,
                 "breakdowns: split,category,ambiguity (|R_0| >= 2 or not; the paper's Table 4),method (methods are "
                 "always separate)")
      ->delimiter(',');
  app.add_option("--grasps", o.grasps,
                 "one `imdial replay -o` output per predictions file, in order: grasp success = hit at 0.5 and "
                 "replay failure \"none\" (a dialogue without a line fails)")
      ->delimiter(',');
  app.add_option("--method", o.method, "method name for lines without \"method\" (default: the file name)");
  app.add_option("--labels", o.labels, "one method name per predictions file, replacing the lines' own (e.g. random,top,infogain)")
      ->delimiter(',');
  app.add_option("--bootstrap", o.bootstrap, "percentile bootstrap intervals with N resamples (0 = off)");
  add_option_with_default(app, "--seed", o.seed, "bootstrap seed (default {})");
  app.add_option("--compare", o.compare, "paired comparison A,B (default: the two methods, when there are two)")
      ->delimiter(',');
  app.add_option("--efficiency", efficiency,
                 choices_help("dialogue end: paper (IoU > 0.5, default) or reference (IoU >= 0.5)", o.efficiency, eval::parse_hit_rule))
      ->check(CLI::IsMember({"paper", "reference"}));
  add_iou_option(app, iou, o.iou);
  app.add_flag("--lenient", o.lenient, "count malformed lines as missing predictions instead of failing (exit 1)");
  app.add_option("--viz", o.viz_dir, "write one PNG per dialogue and index.html (failures first) into DIR");
  add_option_with_default(app, "--viz-tau", o.viz_tau, "threshold that makes a dialogue a failure in --viz (default {})");
  add_media_root_options(app, o.roots, false);
  SelectionArgs selection;
  add_selection_options(app, selection, "score");
  ReportOutput output(app, "the report");
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  for (const auto& f : files) o.predictions.emplace_back(f);
  if (int rc = parse_if_given(app, "--efficiency", efficiency, eval::parse_hit_rule, o.efficiency); rc >= 0) return rc;
  if (int rc = apply_iou_option(app, iou, o.iou); rc >= 0) return rc;
  auto fmt = eval::parse_report_format(format);
  if (!fmt) return report_error(fmt.error());
  // The paper's Table 1 is methods x splits: LaTeX always breaks down by split.
  if (*fmt == eval::ReportFormat::kLatex && std::find(o.by.begin(), o.by.end(), "split") == o.by.end())
    o.by.push_back("split");

  auto selected = selection_from(selection);
  if (!selected) return report_error(selected.error());
  if (selected->active()) {  // the ids to score, from the dataset (the evaluator reads it again, cut down)
    LoadedDataset d = read_imdial_file(o.dataset);
    if (!d.ok()) return report_errors(d.errors);
    auto kept = validators::select_records(*selected, d.records, o.dataset, data_dir());
    if (!kept) return report_error(kept.error());
    if (kept->empty()) return report_error(file_error(o.dataset.string(), "the selection (--where / --ids) keeps none of its " +
                                                                              std::to_string(d.records.size()) + " records"));
    o.selected.emplace();
    for (std::size_t i : *kept) o.selected->insert(d.records[i].id);
  }
  if (auto s = output.open(); !s) return report_error(s.error());
  eval::EvalResult result = eval::run_eval(o);
  if (!result.report) return report_errors(result.errors);
  output.stream() << eval::render_report(*result.report, *fmt);
  if (auto s = output.commit(); !s) return report_error(s.error());
  for (const std::string& e : result.report->errors) std::cerr << "imdial: " << e << '\n';
  if (!result.report->missing.empty())
    std::cerr << "imdial: " << result.report->missing.size() << " missing predictions counted as misses (listed in the report)\n";
  return exit_code(eval::report_exit_code(*result.report));
}

}  // namespace imdial::tools
