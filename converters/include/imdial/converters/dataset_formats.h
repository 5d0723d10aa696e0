// The table of dataset formats imdial reads and writes. A new format is one reader/writer pair
// added to the table in src/dataset_formats.cc; `imdial convert`, its --help and the round-trip
// tests all come from the table.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/record.h"

namespace imdial::converters {

// What a reader or writer may need besides the bytes.
struct FormatContext {
  // The split given to records of formats that carry none (prograsp files are one split each).
  Split split = Split::kUnassigned;
  // Folder holding the images named by the input; when set, each image is opened once for its
  // size and sha256. Otherwise `image_size` is assumed and no hash is recorded.
  std::filesystem::path images_dir;
  Size image_size{640, 480};
  // Where the IM-Dial output will live, so image paths can be made relative to it.
  std::filesystem::path output_path;
  // The input file (set by convert): relative paths in it are relative to its folder.
  std::filesystem::path input_path;
  // --dataset: the IM-Dial file whose records a format adds to (coco: boxes as regions).
  std::filesystem::path dataset;
};

struct ConvertStats {
  std::vector<std::string> warnings;  // lossy or repaired points, one line each, named by record
};

struct DatasetFormat {
  std::string_view name;
  std::string_view description;
  std::string_view extension;
  LoadedDataset (*read)(std::istream& in, std::string_view file_name, const FormatContext& context,
                        ConvertStats& stats);
  // nullptr for read-only formats and for those written as a folder.
  Status (*write)(std::ostream& out, const std::vector<Record>& records, const FormatContext& context,
                  ConvertStats& stats);
  // A format written as a folder (yolo): `dir` must not exist or be empty; nullptr otherwise.
  // nullptr `read` with a writer: a write-only format.
  Status (*write_folder)(const std::filesystem::path& dir, const std::vector<Record>& records,
                         const FormatContext& context, ConvertStats& stats) = nullptr;
  bool writable() const { return write || write_folder; }
  bool readable() const { return read != nullptr; }
};

std::span<const DatasetFormat> dataset_formats();
const DatasetFormat* find_dataset_format(std::string_view name);
// "imdial, prograsp, labelstudio, ...": every format, or only those convert can read (--from) or
// write (--to).
enum class FormatUse { kAny, kRead, kWrite };
std::string dataset_format_names(FormatUse use = FormatUse::kAny);

struct ConvertOptions {
  std::filesystem::path input;
  std::filesystem::path output;
  std::string from = "imdial";
  std::string to = "imdial";
  FormatContext context;
  Status check() const;
};

struct ConvertReport {
  std::size_t records = 0;
  std::vector<Error> errors;  // input errors: nothing is written when there are any
  ConvertStats stats;
};

// Reads `input` in format `from`, writes `output` in format `to` (atomically). Writes nothing
// when the input has errors.
ConvertReport convert(const ConvertOptions& options);

}  // namespace imdial::converters
