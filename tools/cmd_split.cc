// imdial split: train / val / test-seen / test-unseen files and a manifest, grouped by image,
// stratified by target category, deterministic for a seed (validators/split.h).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/validators/split.h"

namespace imdial::tools {

int run_split(int argc, char** argv) {
  validators::SplitOptions opt;
  CommandApp app("split",
                 "Split a dataset into one file per split plus manifest.json: an image never lands in two "
                 "splits, target categories are stratified, held-out categories form test-unseen. The same "
                 "input and seed give byte-identical files; nothing is written when the result would not "
                 "pass imdial validate.");
  app.add_option("dataset", opt.input, "IM-Dial file")->required();
  app.add_option("-o,--output", opt.output_dir, "output folder (created)")->required();
  add_option_with_default(app, "--seed", opt.seed, "seed of the assignment, a 64-bit unsigned integer (default {}; the report names it)");
  add_option_with_default(app, "--val", opt.val, "share of the non-held-out dialogues for val (default {})");
  add_option_with_default(app, "--test-seen", opt.test_seen, "share for test-seen (default {})");
  auto* file = app.add_option("--unseen-categories", opt.unseen_categories_file,
                              "file of held-out target categories, one per line ('#' comments)");
  app.add_option("--unseen-fraction", opt.unseen_fraction, "or hold out this share of the target categories, drawn with the seed")
      ->excludes(file);
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  opt.data_dir = data_dir();
  auto report = validators::split_dataset(opt);
  if (!report) return report_error(report.error());
  std::cout << (app.format() == OutputFormat::kJson ? validators::format_split_json(*report) + "\n"
                                               : validators::format_split_text(*report));
  return exit_code(report->written() ? ExitCode::kOk : ExitCode::kFindings);
}

}  // namespace imdial::tools
