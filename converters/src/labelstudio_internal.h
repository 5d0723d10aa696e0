// Shared by the labelstudio_*.cc files only (includes simdjson; never include from a public header).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/converters/labelstudio.h"
#include "imdial/formats/json_read.h"

namespace imdial::converters::ls {

// One element of the export's root: the bytes of a task (JSON) or record (JSON_MIN) object and
// where it starts in the file.
struct TaskText {
  std::string_view text;
  std::uint64_t offset = 0;
  std::size_t index = 0;
  // simdjson::SIMDJSON_PADDING bytes after `text` may be read, so it is parsed in place.
  bool padded = false;
};

// Consecutive root elements, in file order, whose texts point into `bytes` (read from a file) or
// into the caller's text. A chunk is a unit of work: the ingester hands whole chunks to its
// worker threads, so task bytes are read once into the buffer they are parsed from.
struct TaskChunk {
  std::string bytes;
  std::vector<TaskText> tasks;
};
// `fn` may keep a chunk by swapping it for another (its buffer is then reused, e.g. one that a
// worker has finished with); false stops.
using TaskChunkFn = std::function<bool(TaskChunk&)>;
using TaskFn = std::function<bool(const TaskText&)>;

// Splits an export into its root elements without parsing them: a JSON array of objects is read
// in chunks of about `chunk_bytes` (memory independent of the file size); an object root is one
// element. Structural errors (unbalanced brackets, garbage between elements) are reported with
// the byte offset, after the elements before them have been handed out.
Status for_each_task_chunk_in_file(const std::filesystem::path& path, const TaskChunkFn& fn, std::uint64_t* bytes = nullptr,
                                   std::size_t chunk_bytes = std::size_t{4} << 20);
Status for_each_task_chunk_in_text(std::string_view text, std::string_view file_name, const TaskChunkFn& fn,
                                   std::size_t chunk_bytes = std::size_t{4} << 20);
// One element at a time (the same splitting).
Status for_each_task_in_file(const std::filesystem::path& path, const TaskFn& fn, std::uint64_t* bytes = nullptr);
Status for_each_task_in_text(std::string_view text, std::string_view file_name, const TaskFn& fn);

// Parses one element with a reused DOM parser; a syntax error carries file, the absolute byte
// offset and the task index.
class TaskParser {
 public:
  Result<simdjson::dom::element> parse(const TaskText& task, std::string_view file_name);

 private:
  simdjson::dom::parser parser_;
};

// An id written as an int or a string, as text ("17", "a1b2").
std::optional<std::string> id_text(simdjson::dom::element e);

// Percent (0..100 of W, H) -> pixels: the box enclosing the rectangle with top-left (x, y),
// size (w, h) before rotation, turned `rotation` degrees clockwise about (x, y) in pixel space.
// Unrotated boxes use x2 = (x + w) * W / 100 so both corners come from the percent values directly.
struct PixelRect {
  double x = 0, y = 0, w = 0, h = 0;  // pixels, unrotated
  Box box;                            // enclosing axis-aligned box
};
PixelRect percent_to_pixels(double x, double y, double w, double h, double rotation, Size size);

// Where an image reference from task.data points under `images_dir` (converters/LABELSTUDIO.md,
// "Image references"): the candidate paths in the order tried.
std::vector<std::filesystem::path> image_candidates(std::string_view reference, const std::filesystem::path& images_dir);
// The local file name a reference stands for (upload prefix stripped, ?d= decoded): used as the
// record's image file when no images folder is given.
std::string image_local_name(std::string_view reference);
std::string url_decode(std::string_view text);

}  // namespace imdial::converters::ls
