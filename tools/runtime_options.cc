#include "runtime_options.h"

namespace imdial::tools {

void add_user_options(CLI::App& app, std::string& user, bool& oracle_hint, std::span<const std::string_view> names) {
  app.add_option("--user", user, choice_list(names, " | ", user));
  app.add_flag("--oracle-hint", oracle_hint, "the oracle's denials name the target's category");
}

void add_timeout_option(CLI::App& app, double& seconds) {
  add_option_with_default(app, "--timeout", seconds, "process backend: seconds per request (default {})");
}

int apply_dialogue_flags(const CLI::App& app, const std::string& strategy, bool no_merge, runtime::DialogueOptions& dialogue) {
  dialogue.merge = !no_merge;
  return parse_if_given(app, "--strategy", strategy, runtime::parse_strategy, dialogue.strategy);
}

}  // namespace imdial::tools
