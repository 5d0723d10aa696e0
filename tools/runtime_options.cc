#include "runtime_options.h"

#include "scoring_options.h"

namespace imdial::tools {

void add_user_options(CLI::App& app, std::string& user, bool& oracle_hint, std::span<const std::string_view> names) {
  app.add_option("--user", user, choice_list(names, " | ", user));
  app.add_flag("--oracle-hint", oracle_hint, "the oracle's denials name the target's category");
}

void add_timeout_option(CLI::App& app, double& seconds) {
  add_option_with_default(app, "--timeout", seconds, "process backend: seconds per request (default {})");
}

void add_dialogue_flags(CLI::App& app, DialogueFlags& flags, const runtime::DialogueOptions& defaults,
                        const std::string& strategy_help) {
  app.add_option("--strategy", flags.strategy, choices_help(strategy_help, defaults.strategy, runtime::parse_strategy));
  CLI::Option* merge = app.add_option("--merge-iou", flags.merge_iou,
                                      "merge a proposal into a candidate it overlaps with IoU >= X (off by default: "
                                      "every proposal is appended, duplicates included, as the reference)");
  app.add_flag("--no-merge", flags.no_merge, "append every proposal (the default, said explicitly)")->excludes(merge);
  add_iou_option(app, flags.iou, defaults.iou);
}

int apply_dialogue_flags(const CLI::App& app, const DialogueFlags& flags, runtime::DialogueOptions& dialogue) {
  if (app.count("--merge-iou")) dialogue.merge_iou = flags.merge_iou;
  if (flags.no_merge) dialogue.merge_iou.reset();
  if (int rc = apply_iou_option(app, flags.iou, dialogue.iou); rc >= 0) return rc;
  return parse_if_given(app, "--strategy", flags.strategy, runtime::parse_strategy, dialogue.strategy);
}

}  // namespace imdial::tools
