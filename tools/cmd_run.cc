// imdial run: PROGrasp (Algorithm 1) or one of its ablations over a dataset; traces out.
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "runtime_options.h"
#include "imdial/formats/json.h"
#include "imdial/runtime/run.h"

namespace imdial::tools {

int run_run(int argc, char** argv) {
  runtime::RunOptions o;
  std::string method;  // parsed when given
  DialogueFlags flags;
  double stop_at = 0;
  CommandApp app("run",
                 "Run PROGrasp's pragmatic inference (Algorithm 1) or an ablation on every record of an IM-Dial "
                 "dataset, with module backends and a user; write one trace per dialogue (runtime/README.md).");
  app.add_option("dataset", o.dataset, "IM-Dial dataset (JSON Lines)")->required();
  app.add_option("--modules", o.modules, "process:CMD | recorded:FILE | baseline:MODEL.json")->required();
  add_media_root_options(app, o.roots, false);
  add_user_options(app, o.user, o.oracle_hint, runtime::user_names());
  app.add_option("--method", method,
                 choices_help("prograsp (default) | silent | literal | aint-only | gdh | random-pick (the paper's Random)",
                              o.dialogue.method, runtime::parse_method));
  add_option_with_default(app, "--rounds,-T", o.dialogue.rounds, "rounds T (default {}; the reference notebook uses 2)");
  add_option_with_default(app, "--lambda", o.dialogue.lambda, "rationality lambda in [0, 1] (default {})");
  add_dialogue_flags(app, flags, o.dialogue, "question region: random (default, the paper) | top | infogain");
  add_option_with_default(app, "--seed", o.dialogue.seed, "seed (default {})");
  app.add_option("--stop-at", stop_at, "stop asking once the top posterior reaches P");
  app.add_option("--label", o.dialogue.label,
                 "the method name the traces carry (default: the method, plus -STRATEGY when --strategy is not the "
                 "default: prograsp-top); name runs that differ in --lambda or --rounds apart to evaluate them together");
  app.add_option("--id", o.id, "run only this record");
  app.add_option("--record", o.record, "also write the module trips here (replay with --modules recorded:FILE)");
  app.add_option("--draw", o.draw, "with --id: write a PNG with the candidates, r^q, r_hat (red) and r* (green)");
  add_timeout_option(app, o.timeout_seconds);
  app.add_option("-o,--output", o.output, "traces (JSON Lines, one per dialogue)")->required();
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  if (int rc = parse_if_given(app, "--method", method, runtime::parse_method, o.dialogue.method); rc >= 0) return rc;
  if (int rc = apply_dialogue_flags(app, flags, o.dialogue); rc >= 0) return rc;
  if (app.count("--stop-at")) o.dialogue.stop_at = stop_at;
  // A person answers: draw the dialogue for them too.
  if (!o.id.empty() && o.draw.empty() && !runtime::is_simulated_user(o.user)) {
    o.draw = o.output;
    o.draw.replace_extension(".png");
  }
  auto summary = runtime::run(o);
  if (!summary) return report_error(summary.error());
  if (app.format() == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("dialogues").value(static_cast<std::int64_t>(summary->dialogues));
    w.key("hits").value(static_cast<std::int64_t>(summary->hits)).key("with_target").value(static_cast<std::int64_t>(summary->with_target));
    w.key("trips").value(static_cast<std::int64_t>(summary->trips)).key("output").value(o.output.string());
    if (!o.draw.empty()) w.key("drawing").value(o.draw.string());
    w.end_object();
    std::cout << w.str() << '\n';
  } else {
    std::cout << "wrote " << summary->dialogues << " traces to " << o.output.string() << " (" << summary->hits << "/"
              << summary->with_target << " hit r* at IoU 0.5; " << summary->trips << " module round trips)\n";
    if (!o.draw.empty()) std::cout << "drew " << o.draw.string() << '\n';
  }
  return 0;
}

}  // namespace imdial::tools
