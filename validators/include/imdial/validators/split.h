// `imdial split`: assigns every dialogue of a dataset to train / val / test-seen / test-unseen
// (test-cluttered records keep their split), one file per split plus manifest.json.
//   - grouped by image (image_key: sha256, else the file): an image never lands in two splits;
//   - held-out categories: an image whose dialogues all have a target of a held-out category goes
//     to test-unseen; an image that shows a held-out category otherwise is kept out of train;
//     train therefore never shows a held-out category;
//   - stratified by target category (each image counts under its most frequent target category);
//   - deterministic: the same input bytes, options and seed give byte-identical files
//     (std::mt19937_64 with our own uniform mapping; see validators/README.md);
//   - the outputs are validated before anything is written; with error findings nothing is.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/formats/record.h"
#include "imdial/validators/rules.h"

namespace imdial::validators {

struct SplitOptions {
  std::filesystem::path input;
  std::filesystem::path output_dir;  // created when missing
  std::uint64_t seed = 0;
  double val = 0.2;        // share of the records that are not held out
  double test_seen = 0.0;  // idem
  std::filesystem::path unseen_categories_file;  // one category per line, '#' comments
  double unseen_fraction = 0.0;                  // or: this share of the target categories, drawn with the seed
  std::filesystem::path data_dir;                // for validating the outputs (words/)

  Status check() const;
};

struct SplitPart {
  Split split = Split::kUnassigned;
  std::filesystem::path file;
  std::size_t records = 0;
  std::size_t images = 0;
  std::map<std::string, std::size_t> categories;  // target category -> records
};

struct SplitReport {
  std::vector<SplitPart> parts;  // non-empty splits, in Split order
  std::vector<std::string> unseen_categories;
  std::filesystem::path manifest;
  // Split files an earlier split into this folder wrote (its manifest names them) that this one
  // did not: removed once the new manifest is written, so the folder holds one split.
  std::vector<std::filesystem::path> removed;
  std::vector<std::string> notes;  // what a reader of the split should know (held-out targets elsewhere)
  std::uint64_t seed = 0;         // the seed used (the command's default when none was given)
  std::vector<Finding> findings;  // why nothing was written (error findings of the outputs)
  std::vector<Finding> warnings;  // warning findings of the outputs (files were written)
  bool written() const { return findings.empty(); }
};

// Error = unreadable input (bad lines, missing file, unknown held-out category) or an output
// that cannot be written: exit 2. Findings (nothing written): exit 1.
Result<SplitReport> split_dataset(const SplitOptions& options);

// The split's uniform integer in [0, n) from a 64-bit generator, by rejection (so the result is
// the same on every standard library, unlike std::uniform_int_distribution).
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n);

std::string format_split_text(const SplitReport& report);
std::string format_split_json(const SplitReport& report);

}  // namespace imdial::validators
