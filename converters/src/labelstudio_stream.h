// Splitting a Label Studio export into its root elements (tasks, or JSON_MIN records) and parsing
// one (labelstudio_stream.cc); labelstudio_reader.h reads what is in them. Includes simdjson:
// include only from the labelstudio_*.cc files, never from a public header.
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

// Splits an export into its root elements without parsing them: a JSON array of objects is read
// in chunks of about `chunk_bytes` (memory independent of the file size); an object root is one
// element. Structural errors (unbalanced brackets, garbage between elements) are reported with
// the byte offset, after the elements before them have been handed out.
Status for_each_task_chunk_in_file(const std::filesystem::path& path, const TaskChunkFn& fn, std::uint64_t* bytes = nullptr,
                                   std::size_t chunk_bytes = std::size_t{4} << 20);
Status for_each_task_chunk_in_text(std::string_view text, std::string_view file_name, const TaskChunkFn& fn,
                                   std::size_t chunk_bytes = std::size_t{4} << 20);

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

}  // namespace imdial::converters::ls
