// imdial sweep: the runtime over a lambda x T grid (the paper's Figure 4): traces, CSV, PNG.
#include <cmath>
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/json.h"
#include "imdial/formats/text.h"
#include "imdial/runtime/sweep.h"
#include "runtime_options.h"

namespace imdial::tools {

int run_sweep(int argc, char** argv) {
  runtime::SweepOptions o;
  // The grid as text (SweepOptions holds it parsed): the paper's Figure 4 by default.
  std::string lambdas = "0:1:0.1", rounds = "1,2,3";
  DialogueFlags flags;
  CommandApp app("sweep",
                 "Run PROGrasp over a grid of lambda x T (in parallel) and write the traces, DIR/sweep.csv and "
                 "DIR/sweep.png: Acc@tau against lambda per T, with each T's upper bound (the paper's Figure 4).");
  app.add_option("dataset", o.dataset, "IM-Dial dataset (JSON Lines)")->required();
  app.add_option("--modules", o.modules, "process:CMD | recorded:FILE | baseline:MODEL.json (one backend per job)")->required();
  add_media_root_options(app, o.roots, false);
  add_option_with_default(app, "--lambda", lambdas, "START:STOP:STEP or a list (default {})");
  add_option_with_default(app, "--rounds,-T", rounds, "round counts (default {})");
  add_option_with_default(app, "--jobs,-j", o.jobs, "parallel jobs (default {})");
  add_option_with_default(app, "--tau", o.tau, "IoU threshold of the plotted accuracy (default {})");
  add_user_options(app, o.user, o.oracle_hint, runtime::simulated_user_names());
  add_dialogue_flags(app, flags, o.dialogue, "random (default) | top | infogain");
  add_option_with_default(app, "--seed", o.dialogue.seed, "seed (default {})");
  add_timeout_option(app, o.timeout_seconds);
  app.add_option("-o,--output", o.output_dir, "output folder")->required();
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  auto l = runtime::parse_grid(lambdas);
  if (!l) return report_error(l.error());
  o.lambdas = *l;
  auto t = runtime::parse_grid(rounds);
  if (!t) return report_error(make_error(t.error().message, "--rounds"));
  for (double v : *t) {
    if (v != std::floor(v)) return report_error(make_error("round counts are integers", "--rounds"));
    o.rounds.push_back(static_cast<int>(v));
  }
  if (int rc = apply_dialogue_flags(app, flags, o.dialogue); rc >= 0) return rc;
  auto rows = runtime::sweep(o);
  if (!rows) return report_error(rows.error());
  if (app.format() == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("grid_points").value(static_cast<std::int64_t>(rows->size()));
    w.key("csv").value((o.output_dir / "sweep.csv").string()).key("png").value((o.output_dir / "sweep.png").string());
    w.end_object();
    std::cout << w.str() << '\n';
    return 0;
  }
  std::cout << "ran " << plural(rows->size(), "grid point") << "; wrote " << (o.output_dir / "sweep.csv").string() << " and "
            << (o.output_dir / "sweep.png").string() << '\n';
  return 0;
}

}  // namespace imdial::tools
