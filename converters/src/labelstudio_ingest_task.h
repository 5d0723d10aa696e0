// One task of an ingest, on a worker thread: its annotations read (labelstudio_reader.h), the
// conformance policy on annotations applied (cancelled and empty ones skipped, predictions, the
// choice among several), the image and cloud resolved (labelstudio_images.h), and each chosen
// annotation assembled (labelstudio_assemble.h). The result is a BatchResult per chunk of tasks,
// which the pipeline (labelstudio_ingest.cc) commits in file order.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "labelstudio_assemble.h"
#include "labelstudio_images.h"
#include "labelstudio_item.h"
#include "labelstudio_reader.h"

namespace imdial::converters::ls {

// A record's image size from the export, to be checked against the decoded image at commit.
struct ImageCheck {
  std::shared_ptr<const ImageFactsCache::Image> image;
  Size size;         // what the export says
  std::string file;  // the record's image file, for the message
};

// A record made by a worker, committed (duplicate check, output, count) in task order.
struct Emitted {
  std::string id;
  std::size_t line_begin = 0, line_size = 0;  // the formatted record and its newline, in BatchResult::lines
  std::optional<Record> record;   // with keep_records
  std::size_t errors_before = 0;  // errors of its batch before it: keeps the report's order
  std::uint64_t offset = 0;       // its task's, for the duplicate message
  std::string where;
  std::optional<ImageCheck> check;
};

// What a worker made of one chunk of tasks.
struct BatchResult {
  IngestReport part;  // counts, skipped items, warnings and errors of these tasks only
  std::vector<Emitted> emitted;
  std::string lines;  // the emitted records, formatted, one per line
  bool stop = false;  // a task could not be parsed: the rest of the file cannot be trusted
};

// One per worker thread: the reader, the worker's resolved files and the item buffer are reused
// from task to task.
class TaskIngester {
 public:
  TaskIngester(const IngestOptions& options, const LabelStudioMapping& mapping, std::string file, ImageFactsCache& images);

  // Adds what the task gives to `out`. False to stop the batch: its errors reached max_errors.
  bool ingest(simdjson::dom::element root, const TaskText& text, BatchResult& out);

 private:
  bool json_task(const ExportTask& task, const std::string& where, BatchResult& out);
  // Reads and assembles one annotation; false when reading it failed (the task stops).
  bool dialogue(const ExportTask& task, const ExportAnnotation& annotation, bool several, const std::string& where,
                BatchResult& out);
  AssembledDialogue assemble(const ExportTask& task, const ExportAnnotation& annotation, bool several,
                             const std::string& where, std::shared_ptr<const ImageFactsCache::Image>& image);
  void emit(AssembledDialogue&& dialogue, const ExportTask& task, const std::string& annotation, const std::string& where,
            std::shared_ptr<const ImageFactsCache::Image> image, BatchResult& out);
  bool more(const BatchResult& out) const { return out.part.errors.size() < opt_.max_errors; }

  const IngestOptions& opt_;
  const LabelStudioMapping& map_;
  std::string file_;
  LabelStudioReader reader_;
  TaskFiles files_;
  std::vector<Item> items_;  // reused: its buffer grows once, not per task
  ExportAnnotations annotations_;
};

}  // namespace imdial::converters::ls
