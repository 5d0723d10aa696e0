// `imdial sweep`: the runtime over a grid of lambda x T (the paper's Figure 4), in parallel, with
// the traces, a CSV and a PNG plot of Acc@tau against lambda per T with each T's upper bound.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/runtime/dialogue.h"
#include "imdial/runtime/sweep_plot.h"

namespace imdial::runtime {

struct SweepOptions {
  std::filesystem::path dataset;
  MediaRoots roots;               // --image-root: where the images resolve
  std::string modules;            // backend SPEC; each job opens its own backend
  std::string user = "oracle";    // oracle | dataset
  bool oracle_hint = false;
  std::vector<double> lambdas;    // e.g. parse_grid("0:1:0.1")
  std::vector<int> rounds;        // e.g. {1, 2, 3}
  int jobs = 1;
  double tau = 0.9;               // the accuracy plotted (the paper: Acc@0.9)
  double timeout_seconds = 120;
  DialogueOptions dialogue;       // strategy, seed, merge, ... (method prograsp; lambda/rounds from the grid)
  std::filesystem::path output_dir;  // traces-T{T}-lambda{L}.jsonl, sweep.csv, sweep.png
  Status check() const;
};

// "0:1:0.1" (start:stop:step, stop included) or "0,0.5,0.9".
Result<std::vector<double>> parse_grid(std::string_view text);

Result<std::vector<SweepRow>> sweep(const SweepOptions& options);

}  // namespace imdial::runtime
