// imdial stats: counts, histograms and charts of a dataset (validators/stats.h).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/install_layout.h"
#include "imdial/validators/stats.h"
#include "selection_options.h"

namespace imdial::tools {

int run_stats(int argc, char** argv) {
  validators::StatsOptions opt;
  CommandApp app("stats",
                 "Dataset statistics: dialogues per split, target category histogram, candidates per "
                 "dialogue, rounds, utterance length, box sizes; --plots writes them as PNG charts.");
  app.add_option("dataset", opt.inputs, "IM-Dial files")->required();
  app.add_option("--plots", opt.plots_dir, "folder for PNG charts (created)");
  SelectionArgs selection;
  add_selection_options(app, selection, "count");
  app.add_format_option();
  ReportOutput output(app, "the statistics");
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  auto selected = selection_from(selection);
  if (!selected) return report_error(selected.error());
  opt.selection = std::move(*selected);
  opt.data_dir = data_dir();
  if (auto s = output.open(); !s) return report_error(s.error());
  auto report = validators::run_stats(opt);
  if (!report) return report_error(report.error());
  output.stream() << (app.format() == OutputFormat::kJson ? validators::format_stats_json(report->stats) + "\n"
                                                          : validators::format_stats_text(report->stats));
  if (auto s = output.commit(); !s) return report_error(s.error());
  if (app.format() == OutputFormat::kText)
    for (const auto& p : report->plots) std::cout << "wrote " << p.string() << '\n';
  return 0;
}

}  // namespace imdial::tools
