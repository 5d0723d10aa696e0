// The command table of the imdial binary: one row per subcommand. `imdial --help`, the
// "did you mean" hint and any listing come from this table (commands.cc).
#pragma once

#include <span>
#include <string_view>

namespace imdial::tools {

// A subcommand's entry: argv[0] is the command name. Returns the process exit code.
using CommandMain = int (*)(int argc, char** argv);

struct Command {
  std::string_view name;
  std::string_view summary;
  CommandMain run;
};

std::span<const Command> commands();
const Command* find_command(std::string_view name);
// The closest command name to a typo, or empty.
std::string_view suggest_command(std::string_view typo);

// Entries, in cmd_<name>.cc files.
int run_convert(int argc, char** argv);
int run_ingest(int argc, char** argv);
int run_labelstudio(int argc, char** argv);
int run_quantize(int argc, char** argv);
int run_dequantize(int argc, char** argv);
int run_validate(int argc, char** argv);
int run_split(int argc, char** argv);
int run_relocate(int argc, char** argv);
int run_stats(int argc, char** argv);
int run_merge(int argc, char** argv);
int run_filter(int argc, char** argv);
int run_diff(int argc, char** argv);
int run_export(int argc, char** argv);
int run_eval(int argc, char** argv);
int run_run(int argc, char** argv);
int run_train_baseline(int argc, char** argv);
int run_module_server(int argc, char** argv);
int run_module_check(int argc, char** argv);
int run_sweep(int argc, char** argv);
int run_replay(int argc, char** argv);
int run_replay_bench(int argc, char** argv);
int run_synth(int argc, char** argv);
int run_annotate(int argc, char** argv);

}  // namespace imdial::tools
