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

// After parsing: --strategy (when given, as text) and --no-merge into `dialogue`. Returns -1 to
// carry on, else the exit code.
int apply_dialogue_flags(const CLI::App& app, const std::string& strategy, bool no_merge, runtime::DialogueOptions& dialogue);

}  // namespace imdial::tools
