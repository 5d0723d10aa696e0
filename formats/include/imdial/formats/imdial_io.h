// Reading and writing IM-Dial v1 files (JSON Lines, one Record per line; formats/IMDIAL.md).
// Reading never stops at the first bad record: every bad line is reported as
// FILE:LINE: field path: message, and the good records are still returned. All reading goes
// through one reader (imdial_reader.h); the functions here are its convenience forms. Writing is
// canonical, so write(read(write(x))) == write(x) byte for byte, and file writes are atomic.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/error.h"
#include "imdial/formats/record.h"

namespace imdial {

class JsonObject;
class JsonWriter;

struct ReadOptions {
  // Region indices (candidates, ask, target) must be in range; records whose references are
  // broken cannot be used by anything downstream. Validators turn this off to report them as
  // findings next to their other rules.
  bool check_references = true;
  // Record ids must be unique within the file.
  bool check_unique_ids = true;
  // A file without records (empty, or blank lines only) is "FILE: no records": a command that
  // reads nothing and succeeds hides a wrong path or a failed step before it.
  bool allow_empty = false;
};

struct LoadedDataset {
  std::vector<Record> records;
  std::vector<Error> errors;  // one per bad record (or one for an unreadable file)
  // Line number (1-based) of each record in `records`.
  std::vector<std::int64_t> lines;
  bool ok() const { return errors.empty(); }
};

// One line (without its '\n') to a Record. `file` and `line` only label errors.
Result<Record> parse_imdial_record(std::string_view line, const ReadOptions& options = {},
                                   std::string_view file = {}, std::int64_t line_number = 0);
// One line as the readers take it (`overlong`: longer than the line limit, from LineReader):
// nullopt for a blank line, else the record or the line's error.
std::optional<Result<Record>> parse_imdial_line(std::string_view line, bool overlong, const ReadOptions& options,
                                                std::string_view file, std::int64_t line_number);
// The structural invariants that need more than the JSON types (index ranges).
Status check_record_references(const Record& record);

// The canonical one-line JSON of a record, without the trailing '\n'.
std::string format_imdial_record(const Record& record);
// The same, appended to `out` (no newline), for writers that batch many records in one buffer.
void append_imdial_record(std::string& out, const Record& record);

// Every record in memory, with the errors of the bad lines and, last, the one that stopped the
// reading (the file cannot be opened, a read error).
LoadedDataset read_imdial(std::istream& in, std::string_view name, const ReadOptions& options = {});
LoadedDataset read_imdial_file(const std::filesystem::path& path, const ReadOptions& options = {});

void write_imdial(std::ostream& out, const std::vector<Record>& records);
Status write_imdial_file(const std::filesystem::path& path, const std::vector<Record>& records);

// Streams every record of `input` through `fn` into `output` (atomically, one record in memory
// at a time). Every bad record and every failure of `fn` is returned, located by line; the output
// is written only when there are none.
std::vector<Error> map_imdial_file(const std::filesystem::path& input, const std::filesystem::path& output,
                                   const std::function<Status(Record&)>& fn, std::size_t* count = nullptr,
                                   const std::function<void(std::size_t done)>& progress = {});

// Camera intrinsics as the JSON object {"fx", "fy", "cx", "cy"} (IM-Dial's cloud.intrinsics, also
// the Label Studio mapping's): the one reader (checks with check_intrinsics, failing at the
// object's path) and writer.
Intrinsics read_intrinsics(JsonObject& object);
void write_intrinsics(JsonWriter& w, const Intrinsics& intrinsics);

// The path of a file a record refers to (image, cloud): relative paths are relative to the
// folder holding the dataset file.
std::filesystem::path resolve_relative(const std::filesystem::path& dataset_file,
                                       const std::string& referenced);

}  // namespace imdial
