// imdial eval: predictions or runtime traces against an IM-Dial dataset -> metrics report.
#include <algorithm>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/eval/evaluate.h"
#include "imdial/formats/atomic_file.h"

namespace imdial::tools {

int run_eval(int argc, char** argv) {
  eval::EvalOptions o;
  std::vector<std::string> files;
  std::string format = "text", efficiency = "paper", output;
  auto app_ptr = make_app("eval",
                          "Score predictions (eval/PREDICTIONS.md; runtime traces are valid predictions) against an "
                          "IM-Dial dataset: Acc@tau, upper bound per round count, communicative efficiency, with counts, "
                          "95% intervals and a paired comparison of two methods.");
  CLI::App& app = *app_ptr;
  app.add_option("predictions", files, "prediction / trace files (JSON Lines)")->required();
  app.add_option("--dataset", o.dataset, "the IM-Dial dataset the ids refer to")->required();
  app.add_option("--thresholds", o.thresholds, "IoU thresholds tau, comma-separated (default 0.5,0.9)")->delimiter(',');
  app.add_option("--format", format, "text (default), md, csv, json or latex (the paper's Tables 1 and 3)")
      ->check(CLI::IsMember({"text", "md", "markdown", "csv", "json", "latex", "tex"}));
  app.add_option("--by", o.by, "breakdowns: split,category,method (methods are always separate)")->delimiter(',');
  app.add_option("--method", o.method, "method name for lines without \"method\" (default: the file name)");
  app.add_option("--labels", o.labels, "one method name per predictions file, replacing the lines' own (e.g. random,top,infogain)")
      ->delimiter(',');
  app.add_option("--bootstrap", o.bootstrap, "percentile bootstrap intervals with N resamples (0 = off)");
  app.add_option("--seed", o.seed, "bootstrap seed (default 7)");
  app.add_option("--compare", o.compare, "paired comparison A,B (default: the two methods, when there are two)")
      ->delimiter(',');
  app.add_option("--efficiency", efficiency, "dialogue end: paper (IoU > 0.5, default) or reference (IoU >= 0.5)")
      ->check(CLI::IsMember({"paper", "reference"}));
  app.add_flag("--lenient", o.lenient, "count malformed lines as missing predictions instead of failing (exit 1)");
  app.add_option("--viz", o.viz_dir, "write one PNG per dialogue and index.html (failures first) into DIR");
  app.add_option("--viz-tau", o.viz_tau, "threshold that makes a dialogue a failure in --viz (default 0.5)");
  app.add_option("-o,--output", output, "write the report to FILE (atomically) instead of stdout");
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  for (const auto& f : files) o.predictions.emplace_back(f);
  o.efficiency = *eval::parse_hit_rule(efficiency);  // CLI11 checked the name
  auto fmt = eval::parse_report_format(format);
  if (!fmt) return report_error(fmt.error());
  // The paper's Table 1 is methods x splits: LaTeX always breaks down by split.
  if (*fmt == eval::ReportFormat::kLatex && std::find(o.by.begin(), o.by.end(), "split") == o.by.end())
    o.by.push_back("split");

  eval::EvalResult result = eval::run_eval(o);
  if (!result.report) return report_errors(result.errors);
  const std::string text = eval::render_report(*result.report, *fmt);
  if (output.empty()) {
    std::cout << text;
  } else if (auto s = write_file_atomically(output, text); !s) {
    return report_error(s.error());
  }
  for (const std::string& e : result.report->errors) std::cerr << "imdial: " << e << '\n';
  if (!result.report->missing.empty())
    std::cerr << "imdial: " << result.report->missing.size() << " missing predictions counted as misses (listed in the report)\n";
  return exit_code(eval::report_exit_code(*result.report));
}

}  // namespace imdial::tools
