// `imdial stats`: what a dataset holds: counts per split, the target category histogram,
// candidates per dialogue, rounds, utterance length and box sizes; as text, JSON, and PNG charts
// (bar charts and histograms with axes, ticks and titles, drawn with OpenCV).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/formats/record.h"
#include "imdial/validators/select.h"

namespace imdial::validators {

// Counts of integer values (e.g. candidates per dialogue -> number of dialogues).
using IntHistogram = std::map<int, std::size_t>;

struct Summary {
  std::size_t n = 0;
  double min = 0, max = 0, mean = 0, median = 0;
};
Summary summarize(std::vector<double> values);

struct DatasetStats {
  std::size_t records = 0;
  std::size_t images = 0;   // distinct (sha256, else file)
  std::size_t regions = 0;
  std::map<std::string, std::size_t> records_per_split;  // split name -> dialogues
  std::map<std::string, std::size_t> images_per_split;
  std::vector<std::pair<std::string, std::size_t>> categories;  // target category -> dialogues, most first; "" = none
  IntHistogram candidates;         // |R_0| -> dialogues
  IntHistogram rounds;             // N -> dialogues
  IntHistogram utterance_words;    // words in the utterance -> dialogues
  Summary utterance;               // words
  Summary box_side;                // sqrt(area) of every region, pixels
  Summary target_side;             // sqrt(area) of the targets, pixels
  std::vector<double> box_sides;   // every region's sqrt(area), for the histogram
};

DatasetStats compute_stats(const std::vector<Record>& records,
                           const std::vector<std::filesystem::path>& record_files = {});

struct StatsOptions {
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path plots_dir;  // empty = no plots
  Selection selection;              // --where / --ids: the records counted
  std::filesystem::path data_dir;   // for a --where on findings (words/)
  Status check() const;
};

struct StatsReport {
  DatasetStats stats;
  std::vector<std::filesystem::path> plots;  // PNG files written
};

// Reads the inputs (strictly: a bad line is an Error, exit 2), computes, and writes the plots.
Result<StatsReport> run_stats(const StatsOptions& options);

// One PNG per chart into `dir` (created when missing), each written atomically:
// splits.png, categories.png, candidates.png, rounds.png, utterance_length.png, box_size.png.
Result<std::vector<std::filesystem::path>> write_plots(const DatasetStats& stats, const std::filesystem::path& dir);

std::string format_stats_text(const DatasetStats& stats);
std::string format_stats_json(const DatasetStats& stats);

}  // namespace imdial::validators
