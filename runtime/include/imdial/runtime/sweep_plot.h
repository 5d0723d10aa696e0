// The sweep's table and plot (the paper's Figure 4): Acc@tau against lambda, one line per round
// count T, with each T's upper bound as a dashed line. `sweep` (sweep.h) collects the rows; the
// plot is drawn through formats' line chart (chart.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "imdial/formats/error.h"

namespace imdial::runtime {

struct SweepRow {
  double lambda = 0;
  int rounds = 1;          // T
  double accuracy = 0;     // Acc@tau in [0, 1]
  double upper_bound = 0;  // the upper bound for this T in [0, 1] (the same for every lambda)
  std::int64_t hits = -1;  // optional counts behind accuracy (-1 = not given)
  std::int64_t n = -1;
};

struct SweepPlotOptions {
  std::string title = "Validation Acc@0.9 vs lambda";
  std::string y_label = "Acc@0.9 (%)";
  int width = 800;
  int height = 560;
};

// "lambda,rounds,accuracy,upper_bound,hits,n" with one row per input row, sorted by (T, lambda).
std::string format_sweep_csv(const std::vector<SweepRow>& rows);
// Writes the CSV and the PNG (atomically). Errors when rows is empty or a value is out of range.
Status write_sweep_outputs(const std::vector<SweepRow>& rows, const std::filesystem::path& csv,
                           const std::filesystem::path& png, const SweepPlotOptions& options = {});

}  // namespace imdial::runtime
