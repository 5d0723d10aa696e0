// `imdial diff A B`: what changed between two versions of a dataset, record by record (matched by
// id): added, removed, and for each changed record every field that differs, with a box's move in
// pixels and a text's before and after (validators/README.md "`imdial diff`").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"
#include "imdial/formats/record.h"

namespace imdial::validators {

struct FieldChange {
  enum Kind { kBox, kText, kValue } kind = kValue;
  std::string field;   // "regions[1].box", "utterance", "target", ...
  std::string before;  // as text: a box "x1,y1,x2,y2", a text as written, a value as JSON
  std::string after;
  double moved = 0;    // kBox: the largest corner displacement, pixels
};

struct RecordChange {
  std::string id;
  std::vector<FieldChange> changes;
};

struct DatasetDiff {
  std::filesystem::path a, b;
  std::size_t a_records = 0, b_records = 0;
  std::vector<std::string> added;    // in B's order
  std::vector<std::string> removed;  // in A's order
  std::vector<RecordChange> changed; // in B's order
  std::size_t unchanged = 0;
  bool same() const { return added.empty() && removed.empty() && changed.empty(); }
};

// The changes of one record (same id) from `a` to `b`; empty when they are equal.
std::vector<FieldChange> diff_records(const Record& a, const Record& b);

// Reads both files (the IM-Dial reader's errors: exit 2) and compares them.
Result<DatasetDiff> diff_datasets(const std::filesystem::path& a, const std::filesystem::path& b);

std::string format_diff_text(const DatasetDiff& diff);
std::string format_diff_json(const DatasetDiff& diff);

}  // namespace imdial::validators
