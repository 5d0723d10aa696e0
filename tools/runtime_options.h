// The options imdial run and imdial sweep share (runtime's RunOptions and SweepOptions).
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "cli.h"
#include "imdial/runtime/dialogue.h"

namespace imdial::tools {

// --user NAME, one of `names` (the bound default marked), and --oracle-hint.
void add_user_options(CLI::App& app, std::string& user, bool& oracle_hint, std::span<const std::string_view> names);

// --timeout SECONDS of a process backend.
void add_timeout_option(CLI::App& app, double& seconds);

// The dialogue options given as text or flags, applied after parsing so that DialogueOptions'
// defaults stay the only defaults.
struct DialogueFlags {
  std::string strategy;  // --strategy, when given
  double merge_iou = 0;  // --merge-iou, when given
  bool no_merge = false; // --no-merge: the default said explicitly
  std::string iou;       // --iou, when given
};

// --strategy (with `strategy_help`), --merge-iou X, --no-merge (they exclude each other) and --iou.
void add_dialogue_flags(CLI::App& app, DialogueFlags& flags, const runtime::DialogueOptions& defaults,
                        const std::string& strategy_help);

// After parsing: the flags given into `dialogue`. Returns -1 to carry on, else the exit code.
int apply_dialogue_flags(const CLI::App& app, const DialogueFlags& flags, runtime::DialogueOptions& dialogue);

}  // namespace imdial::tools
