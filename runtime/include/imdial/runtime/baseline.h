// The built-in baseline modules: learned from an IM-Dial train split, no outside weights. They
// read the scene's annotated regions instead of pixels (runtime/BASELINE.md):
//   VG     naive Bayes association between dialogue words and region categories; proposes the
//          top-k regions, k learned from |R_0| (no turns) and |R_N| (after turns).
//   Q-gen  question templates mined from the train questions ("Do you need the {category}?").
//   A-int  answer polarity (naive Bayes over answer words, labelled by whether r^q was the
//          target) and a category-mention cue ("No, I want the honey jar").
// All scores are natural-log probabilities (<= 0), as the runtime expects (modules.h).
#pragma once

#include <filesystem>
#include <cstdint>
#include <map>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/formats/record.h"
#include "imdial/runtime/modules.h"

namespace imdial::runtime {

struct BaselineModel {
  int version = 1;
  double alpha = 0.5;  // Laplace smoothing
  // VG: word counts per category (documents = the dialogue text that points at the category).
  std::map<std::string, std::map<std::string, double>> vg_counts;
  std::map<std::string, double> vg_totals;
  std::size_t vocabulary = 1;
  int propose_initial = 3;  // boxes proposed from l alone
  int propose_after = 1;    // boxes proposed once there are turns
  // Q-gen: templates with "{category}", most frequent first, with their counts.
  std::vector<std::pair<std::string, int>> templates;
  // A-int: polarity naive Bayes over answer words.
  std::map<std::string, double> yes_counts, no_counts;
  double yes_total = 0, no_total = 0, yes_docs = 0, no_docs = 0;
  // P(the category named in a denial is the target).
  double mention_reliability = 0.8;
  std::vector<std::string> categories;  // known category names (for mention matching)
};

struct TrainReport {
  std::size_t records = 0;
  std::size_t rounds = 0;
  std::size_t templates = 0;
  std::size_t categories = 0;
};

// Learns the model from records (their regions need categories). Fails when no record has any.
Result<BaselineModel> train_baseline(const std::vector<Record>& train, TrainReport* report = nullptr);

std::string format_baseline_model(const BaselineModel& model);
Result<BaselineModel> parse_baseline_model(std::string_view json, std::string_view file_name);
Result<BaselineModel> load_baseline_model(const std::filesystem::path& file);

std::unique_ptr<ModuleBackend> make_baseline_backend(BaselineModel model);

// Lower-case alphanumeric words.
std::vector<std::string> tokenize(std::string_view text);

// Per-module accuracy of a model on a split (runtime/BASELINE.md defines each number).
struct BaselineAccuracy {
  std::size_t records = 0, rounds = 0;
  double vg_top1 = 0;         // top proposal from l alone hits r* (IoU >= 0.5)
  double vg_recall = 0;       // some proposal from l alone hits r*
  double vg_top1_gdh = 0;     // top proposal from the recorded dialogue hits r*
  double qgen_exact = 0;      // generated question for the recorded r^q == recorded question (case-insensitive)
  double aint_polarity = 0;   // polarity (affirm iff r^q is r*) read correctly from the recorded answer
  double aint_top1 = 0;       // argmax of A-int over the record's R_0 is r*
};
BaselineAccuracy evaluate_baseline(const BaselineModel& model, const std::vector<Record>& records);

struct TrainBaselineOptions {
  std::filesystem::path train;
  std::filesystem::path output;
  std::filesystem::path val;  // optional: report val accuracy
  Status check() const;
};
struct TrainBaselineResult {
  TrainReport report;
  std::optional<BaselineAccuracy> train_accuracy, val_accuracy;
};
// Reads the train file (any bad record is an error), learns, writes the model atomically.
Result<TrainBaselineResult> train_baseline_file(const TrainBaselineOptions& options);

// A synthetic IM-Dial-shaped dataset made in code from a seed, for tests and for training the
// baseline before real data exists: tabletop scenes of labelled boxes, intention utterances,
// a question about r^q and a templated answer. `images_dir` (optional) receives one drawn PNG per
// scene; records name them relative to the dataset folder as "images/<id>.png".
struct SyntheticOptions {
  std::uint64_t seed = 1;
  std::size_t count = 100;
  Split split = Split::kTrain;
  std::string id_prefix = "syn";
  double answer_noise = 0.15;  // share of denials that name no category
};
std::vector<Record> make_synthetic_dataset(const SyntheticOptions& options);
// The picture of a synthetic scene: a backdrop, a table (the lower 3/8), each region a filled box
// labelled with its category; a PNG written atomically. The images of write_synthetic_splits and
// of imdial module-check's scene.
Status draw_synthetic_scene(const Scene& scene, const std::filesystem::path& file);
// Writes DIR/train.imdial.jsonl, DIR/val.imdial.jsonl (and DIR/images/*.png).
Status write_synthetic_splits(const std::filesystem::path& dir, std::uint64_t seed, std::size_t train,
                              std::size_t val, bool images);

}  // namespace imdial::runtime
