#include "commands.h"

#include <algorithm>
#include <string>
#include <vector>

#include "cli.h"
#include "imdial/formats/text.h"

namespace imdial::tools {
namespace {

constexpr Command kCommands[] = {
    {"convert", "convert a dataset between formats (imdial, prograsp, coco, yolo; labelstudio in)", &run_convert},
    {"ingest", "ingest a Label Studio export into IM-Dial (imdial ingest labelstudio EXPORT.json ...)", &run_ingest},
    {"labelstudio", "Label Studio: the IM-Dial labeling config, rectangles of any export, tasks back out", &run_labelstudio},
    {"quantize", "box -> <bin_k> tokens, or add the quantised view to a dataset", &run_quantize},
    {"dequantize", "<bin_k> tokens -> box, or boxes from a dataset's quantised view", &run_dequantize},
    {"validate", "check a dataset against the rule catalogue (validators/RULES.md)", &run_validate},
    {"split", "split a dataset by image into train/val/test files and a manifest", &run_split},
    {"merge", "merge IM-Dial files into one: duplicate ids resolved, box conflicts reported, validated", &run_merge},
    {"filter", "the records of a dataset that --where EXPR / --ids FILE select", &run_filter},
    {"diff", "what changed between two versions of a dataset, record by record and field by field", &run_diff},
    {"relocate", "rewrite a dataset's image and cloud paths for a new location", &run_relocate},
    {"stats", "dataset statistics and charts (categories, candidates, rounds, lengths, boxes)", &run_stats},
    {"export", "training files for VG, Q-gen, A-int and the eval file (OFA TSV or JSON Lines)", &run_export},
    {"eval", "score predictions or traces: Acc@tau, upper bound, interactions, intervals, tables", &run_eval},
    {"run", "run PROGrasp (Algorithm 1) or an ablation with module backends and a user; write traces", &run_run},
    {"train-baseline", "learn the built-in baseline VG / Q-gen / A-int from a train split", &run_train_baseline},
    {"module-server", "serve module backends over the process protocol (stdin/stdout)", &run_module_server},
    {"module-check", "check a module server against the process protocol: handshake, every call, timeouts", &run_module_check},
    {"sweep", "run PROGrasp over a lambda x T grid in parallel; CSV and plot (the paper's Figure 4)", &run_sweep},
    {"replay", "replay the object grasping module on recorded clouds (episodes or one --cloud --box)", &run_replay},
    {"replay-bench", "paper's rule vs the full OG pipeline on labelled clouds (centroid error, precision, recall)", &run_replay_bench},
    {"synth", "render a synthetic tabletop scene with exact centres (PCD, PNG, truth.json)", &run_synth},
    {"annotate", "review and correct an IM-Dial file in the browser (Label Studio Frontend, validated saves)", &run_annotate},
};

}  // namespace

#ifndef IMDIAL_WITH_ANNOTATOR
// Built with -DIMDIAL_ANNOTATOR=OFF: the command is listed, its help says why it is absent, and
// running it is an error that says how to have it.
int run_annotate(int argc, char** argv) {
  CommandApp app("annotate", "The web annotator: not in this build (configured with -DIMDIAL_ANNOTATOR=OFF).");
  app.allow_extras();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  return report_error(make_error("this imdial was built without the annotator (-DIMDIAL_ANNOTATOR=OFF): "
                                 "configure with -DIMDIAL_ANNOTATOR=ON (needs npm) to have it",
                                 "annotate"));
}
#endif

std::span<const Command> commands() { return kCommands; }

const Command* find_command(std::string_view name) {
  for (const Command& c : kCommands)
    if (c.name == name) return &c;
  return nullptr;
}

std::string_view suggest_command(std::string_view typo) {
  std::string_view best;
  std::size_t best_d = 3;  // suggest only close names
  for (const Command& c : kCommands) {
    std::size_t d = edit_distance(typo, c.name);
    if (c.name.substr(0, typo.size()) == typo && typo.size() >= 3) d = std::min<std::size_t>(d, 1);
    if (d < best_d) {
      best_d = d;
      best = c.name;
    }
  }
  return best;
}

}  // namespace imdial::tools
