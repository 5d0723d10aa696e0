// Dataset operations curators run between annotation rounds (validators/README.md "Merging and
// filtering"): `imdial merge` (several IM-Dial files into one) and `imdial filter` (the records a
// --where / --ids selection keeps). Both write the records' image and cloud paths for the output's
// folder and write atomically, or nothing; merge validates what it writes (filter writes records
// of one file as they were).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/validators/rules.h"
#include "imdial/validators/select.h"

namespace imdial::validators {

enum class OnDuplicate { kError, kKeepFirst, kKeepLast, kRename };
Result<OnDuplicate> parse_on_duplicate(std::string_view text);  // error | keep-first | keep-last | rename
std::string_view to_string(OnDuplicate policy);

// The merged file's order: the inputs' (the first file's records, then the second's, ...) or the
// records' ids in natural order (ls-9 before ls-10: the task order of a Label Studio ingest, so
// the split files of one dataset merge back into its order). Duplicates are resolved first.
enum class MergeOrder { kInputs, kId };
Result<MergeOrder> parse_merge_order(std::string_view text);  // inputs | id
std::string_view to_string(MergeOrder order);

struct MergeOptions {
  std::vector<std::filesystem::path> inputs;  // in this order
  std::filesystem::path output;
  OnDuplicate on_duplicate = OnDuplicate::kError;
  MergeOrder order = MergeOrder::kInputs;
  // Files whose quantised views (quant: bins and mode) differ are an error; with requantize every
  // record that has one gets it again with the first file's settings.
  bool requantize = false;
  // Two records of one image (by sha256) whose regions of one category overlap at least this much
  // without being the same box are reported as a conflict.
  double conflict_iou = 0.5;
  std::filesystem::path data_dir;  // for validating the output (words/)
  Status check() const;
};

struct MergeReport {
  std::size_t records = 0;   // written
  std::size_t dropped = 0;   // duplicates left out (keep-first / keep-last)
  std::size_t renamed = 0;   // duplicates given a new id (rename: ID-2, ID-3, ...)
  std::vector<std::string> conflicts;  // one line each: the image, the category, both places, how far apart
  std::size_t unhashed = 0;            // records without sha256: their images cannot be matched for conflicts
  std::vector<Finding> findings;       // error findings of the output: nothing was written
  bool written() const { return findings.empty(); }
};

// Error = an input cannot be read, a duplicate id (kError), quantisation settings that differ
// (without requantize), or the output cannot be written: exit 2. Findings: exit 1, nothing written.
Result<MergeReport> merge_datasets(const MergeOptions& options);

struct FilterOptions {
  std::filesystem::path input;
  std::filesystem::path output;
  Selection selection;             // required: --where and/or --ids
  std::filesystem::path data_dir;  // for a --where on findings
  Status check() const;
};

struct FilterReport {
  std::size_t read = 0;
  std::size_t kept = 0;
};

// The selected records of `input`, in order. A selection that keeps nothing is an error (an empty
// file is no dataset for any command).
Result<FilterReport> filter_dataset(const FilterOptions& options);

}  // namespace imdial::validators
