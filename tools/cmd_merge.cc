// imdial merge: several IM-Dial files into one (validators/dataset_ops.h).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/install_layout.h"
#include "imdial/formats/text.h"
#include "imdial/validators/dataset_ops.h"
#include "imdial/validators/diff.h"
#include "selection_options.h"

namespace imdial::tools {

int run_merge(int argc, char** argv) {
  validators::MergeOptions opt;
  std::string on_duplicate, order;
  CommandApp app("merge",
                 "Merge IM-Dial files into one, in the order given (or --order id): duplicate ids are an error unless "
                 "--on-duplicate says how to resolve them; regions of one object drawn differently on one "
                 "image are reported; image and cloud paths are rewritten for the output's folder; the "
                 "output is validated before it is written. Exit 1 when it has error findings (nothing written).");
  app.add_option("datasets", opt.inputs, "IM-Dial files")->required();
  app.add_option("-o,--output", opt.output, "the merged IM-Dial file (written atomically)")->required();
  app.add_option("--on-duplicate", on_duplicate,
                 "a repeated id: error, keep-first, keep-last or rename (ID-2, ID-3, ...) (default " +
                     std::string(validators::to_string(opt.on_duplicate)) + ")");
  app.add_option("--order", order,
                 "the output's order: inputs (each file's records in turn) or id (natural order: ls-9 before "
                 "ls-10, so a dataset's split files merge back into its order) (default " +
                     std::string(validators::to_string(opt.order)) + ")");
  app.add_flag("--requantize", opt.requantize, "files quantised differently: quantise all as the first file");
  add_option_with_default(app, "--conflict-iou", opt.conflict_iou,
                          "report two boxes of one category on one image overlapping at least this much (default {})");
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  if (int rc = parse_if_given(app, "--on-duplicate", on_duplicate, validators::parse_on_duplicate, opt.on_duplicate); rc >= 0)
    return rc;
  if (int rc = parse_if_given(app, "--order", order, validators::parse_merge_order, opt.order); rc >= 0) return rc;
  opt.data_dir = data_dir();
  auto report = validators::merge_datasets(opt);
  if (!report) return report_error(report.error());
  for (const auto& f : report->findings) std::cerr << f.str() << '\n';
  if (!report->written()) {
    std::cerr << "imdial: the merged records do not validate (" << plural(report->findings.size(), "error")
              << "): nothing written\n";
    return exit_code(ExitCode::kFindings);
  }
  for (const auto& c : report->conflicts) std::cerr << "imdial: warning: " << c << '\n';
  if (report->unhashed && opt.inputs.size() > 1)
    std::cerr << "imdial: note: " << plural(report->unhashed, "record") << " without an image sha256 (ingested with --no-images?): "
              << "not checked for box conflicts\n";
  std::cout << "wrote " << plural(report->records, "record") << " from " << plural(opt.inputs.size(), "file") << " to "
            << opt.output.string();
  if (report->dropped) std::cout << " (" << report->dropped << " duplicates left out, " << validators::to_string(opt.on_duplicate) << ")";
  if (report->renamed) std::cout << " (" << report->renamed << " duplicates renamed)";
  if (!report->conflicts.empty()) std::cout << ", " << plural(report->conflicts.size(), "box conflict");
  std::cout << '\n';
  return 0;
}

int run_filter(int argc, char** argv) {
  validators::FilterOptions opt;
  SelectionArgs selection;
  CommandApp app("filter", "The records of an IM-Dial file that --where and/or --ids select, in order (paths "
                           "rewritten for the output's folder).");
  app.add_option("dataset", opt.input, "IM-Dial file")->required();
  app.add_option("-o,--output", opt.output, "the selected records (written atomically)")->required();
  add_selection_options(app, selection, "keep");
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  auto selected = selection_from(selection);
  if (!selected) return report_error(selected.error());
  opt.selection = std::move(*selected);
  opt.data_dir = data_dir();
  auto report = validators::filter_dataset(opt);
  if (!report) return report_error(report.error());
  std::cout << "wrote " << report->kept << " of " << plural(report->read, "record") << " to " << opt.output.string() << '\n';
  return 0;
}

int run_diff(int argc, char** argv) {
  std::filesystem::path a, b;
  CommandApp app("diff", "What changed from dataset A to dataset B, record by record (matched by id): added, removed, "
                         "and each changed field (a box's move in pixels, a text's before and after). Exit 1 when "
                         "they differ, 0 when they are the same.");
  app.add_option("a", a, "the earlier IM-Dial file")->required();
  app.add_option("b", b, "the later IM-Dial file")->required();
  app.add_format_option();
  ReportOutput output(app, "the changes");
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  if (auto s = output.open(); !s) return report_error(s.error());
  auto d = validators::diff_datasets(a, b);
  if (!d) return report_error(d.error());
  output.stream() << (app.format() == OutputFormat::kJson ? validators::format_diff_json(*d) + "\n" : validators::format_diff_text(*d));
  if (auto s = output.commit(); !s) return report_error(s.error());
  return exit_code(d->same() ? ExitCode::kOk : ExitCode::kFindings);
}

}  // namespace imdial::tools
