// imdial train-baseline: learn the built-in baseline modules from a train split.
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/json.h"
#include "imdial/formats/text.h"
#include "imdial/runtime/baseline.h"

namespace imdial::tools {

namespace {
void print_accuracy(const char* name, const runtime::BaselineAccuracy& a) {
  std::cout << name << ": " << plural(a.records, "record") << ", " << plural(a.rounds, "round") << ": VG top-1 " << a.vg_top1
            << ", VG recall " << a.vg_recall << ", VG top-1 with the recorded dialogue " << a.vg_top1_gdh
            << ", Q-gen exact " << a.qgen_exact << ", A-int polarity " << a.aint_polarity << ", A-int top-1 "
            << a.aint_top1 << '\n';
}
void accuracy_json(JsonWriter& w, const runtime::BaselineAccuracy& a) {
  w.begin_object().key("records").value(static_cast<std::int64_t>(a.records)).key("rounds").value(static_cast<std::int64_t>(a.rounds));
  w.key("vg_top1").value(a.vg_top1).key("vg_recall").value(a.vg_recall).key("vg_top1_gdh").value(a.vg_top1_gdh);
  w.key("qgen_exact").value(a.qgen_exact).key("aint_polarity").value(a.aint_polarity).key("aint_top1").value(a.aint_top1);
  w.end_object();
}
}  // namespace

int run_train_baseline(int argc, char** argv) {
  runtime::TrainBaselineOptions o;
  std::filesystem::path synthetic;
  std::uint64_t seed = runtime::SyntheticOptions{}.seed;
  std::size_t n_train = 400, n_val = 100;  // write_synthetic_splits takes the counts; these are the command's
  CommandApp app("train-baseline",
                 "Learn the built-in baseline VG / Q-gen / A-int (runtime/BASELINE.md) from an IM-Dial train "
                 "split whose regions have categories; --val reports per-module accuracy on another split. "
                 "--write-synthetic DIR instead writes a seeded synthetic train/val pair.");
  CLI::Option* train = app.add_option("train", o.train, "IM-Dial train split");
  CLI::Option* output = app.add_option("-o,--output", o.output, "model file (JSON)");
  CLI::Option* val = app.add_option("--val", o.val, "IM-Dial split to report accuracy on");
  // Training options with --write-synthetic would be ignored: refused instead.
  app.add_option("--write-synthetic", synthetic, "write DIR/train.imdial.jsonl, DIR/val.imdial.jsonl and DIR/images/ "
                                                  "(instead of training: not with TRAIN, -o or --val)")
      ->excludes(train)
      ->excludes(output)
      ->excludes(val);
  add_option_with_default(app, "--seed", seed, "--write-synthetic: seed (default {})");
  add_option_with_default(app, "--train-count", n_train, "--write-synthetic: train records (default {})");
  add_option_with_default(app, "--val-count", n_val, "--write-synthetic: val records (default {})");
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  if (!synthetic.empty()) {
    if (auto s = runtime::write_synthetic_splits(synthetic, seed, n_train, n_val, true); !s) return report_error(s.error());
    std::cout << "wrote " << n_train << " train and " << n_val << " val synthetic records to " << synthetic.string() << '\n';
    return 0;
  }
  auto r = runtime::train_baseline_file(o);
  if (!r) return report_error(r.error());
  if (app.format() == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("records").value(static_cast<std::int64_t>(r->report.records));
    w.key("rounds").value(static_cast<std::int64_t>(r->report.rounds)).key("templates").value(static_cast<std::int64_t>(r->report.templates));
    w.key("categories").value(static_cast<std::int64_t>(r->report.categories)).key("output").value(o.output.string());
    w.key("train");
    accuracy_json(w, *r->train_accuracy);
    if (r->val_accuracy) {
      w.key("val");
      accuracy_json(w, *r->val_accuracy);
    }
    w.end_object();
    std::cout << w.str() << '\n';
  } else {
    std::cout << "learned from " << plural(r->report.records, "record") << " (" << plural(r->report.rounds, "round") << ", "
              << r->report.categories << " categories, " << r->report.templates << " question templates); wrote "
              << o.output.string() << '\n';
    print_accuracy("train", *r->train_accuracy);
    if (r->val_accuracy) print_accuracy("val", *r->val_accuracy);
  }
  return 0;
}

}  // namespace imdial::tools
