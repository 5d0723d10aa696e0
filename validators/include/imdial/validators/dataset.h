// A dataset as the validators, `split` and `stats` see it: the records of one or more IM-Dial
// files, each with the file and line it came from.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/record.h"

namespace imdial::validators {

struct Location {
  std::uint32_t file = 0;  // index into Dataset::files
  std::int64_t line = 0;
};

struct Dataset {
  std::vector<std::filesystem::path> files;
  std::vector<Record> records;
  std::vector<Location> where;  // one per record
  // Lines the reader rejected (syntax, types, and with strict ReadOptions broken references or
  // duplicate ids); located FILE:LINE: field.
  std::vector<Error> read_errors;

  const std::filesystem::path& file_of(std::size_t record) const { return files[where[record].file]; }
  void add(const std::filesystem::path& file, LoadedDataset loaded);
};

// Reads every file with `options`. An Error only when a file cannot be opened or read (not a
// file, missing, unreadable); bad lines end up in Dataset::read_errors.
Result<Dataset> load_dataset(const std::vector<std::filesystem::path>& files, const ReadOptions& options);

// What identifies an image across records: "sha256:<hex>" when the record carries a hash, else
// "file:<path>" with the path resolved as every command resolves it (formats/media_paths.h: under
// the roots when given, else against the dataset file) and made lexically normal.
std::string image_key(const Record& record, const std::filesystem::path& dataset_file, const MediaRoots& roots = {});

// The category as the rules compare it (normalise_words of the name): "Water_Bottle" -> "water bottle".
std::string category_key(const std::string& category);

}  // namespace imdial::validators
