// Reading one element of a Label Studio export (labelstudio_stream.cc splits the root into them):
// a task's id, data and annotations (JSON export), or a JSON_MIN record, and an annotation's
// results as items (labelstudio_item.h). The ingest reads the results of the mapping's controls;
// `imdial labelstudio boxes` reads every rectangle of any control. Nothing here decides what is
// skipped or chosen (that is the caller's policy, converters/LABELSTUDIO.md); what is malformed
// comes back as located errors (file, the task's byte offset, field path), in the export's order.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "labelstudio_stream.h"
#include "labelstudio_item.h"

namespace imdial::converters::ls {

// One root element. A JSON task has `annotations` (or `completions`, before LS 1.0) or `data`
// (an import file: predictions only); a JSON_MIN record has neither and is its own data.
struct ExportTask {
  simdjson::dom::element root;
  std::uint64_t offset = 0;  // in the file
  std::size_t index = 0;     // in the root array
  std::optional<std::string> id;  // nullopt: missing, or neither an integer nor a string
  simdjson::dom::element id_element;
  bool json_min = false;
  bool has_annotations = false;
  simdjson::dom::element annotations;  // the list, when has_annotations
  bool data_is_object = false;         // JSON: `data` is present and an object
  simdjson::dom::element data;         // JSON: task.data; JSON_MIN: the record
};

// One annotation or prediction of a task (JSON), or the JSON_MIN record.
struct ExportAnnotation {
  simdjson::dom::element result;  // the result array (JSON) or the record (JSON_MIN)
  AnnotationMeta meta;
  bool was_cancelled = false;
  bool ground_truth = false;
  std::string_view updated_at, created_at;  // into the task's DOM
  bool empty() const;                       // JSON: no results
};

// A task's annotation lists, read in order up to the first malformed entry.
struct ExportAnnotations {
  std::vector<ExportAnnotation> list;   // the annotations (cancelled ones too), then predictions read as annotations
  std::size_t ignored_predictions = 0;  // predictions not read: all of them, or snapshot ids only
  std::size_t listed_predictions = 0;   // the length of `predictions`
  std::size_t drafts = 0;               // the length of `drafts` (read when nothing is malformed)
  std::optional<Error> error;           // the malformed entry; `list` holds those before it
};

// What reading an annotation's results found besides its items, in order.
struct ReadFindings {
  std::vector<Error> errors;
  std::vector<SkippedItem> skipped;  // results of unknown controls, with --ignore-unknown
  std::vector<Warning> warnings;
  std::map<std::string, std::size_t> other_regions;  // rectangles(): non-rectangle regions by type
};

class LabelStudioReader {
 public:
  // `mapping` and `ignore_unknown` say which results items() reads; rectangles() needs neither.
  explicit LabelStudioReader(std::string file, const LabelStudioMapping* mapping = nullptr, bool ignore_unknown = false)
      : file_(std::move(file)), map_(mapping), ignore_unknown_(ignore_unknown) {}

  // The element's kind, id and data; an error when it is not an object.
  Status task(simdjson::dom::element root, const TaskText& text, ExportTask& task) const;
  // A JSON task's annotations and, when `read_predictions`, its predictions as annotations.
  // `where` ("task T") starts the field paths.
  void annotations(const ExportTask& task, const std::string& where, bool read_predictions, ExportAnnotations& out) const;
  // The JSON_MIN record as an annotation (annotation_id, annotator).
  ExportAnnotation json_min_annotation(const ExportTask& task) const;

  // The results of the mapping's controls: boxes, texts, categories and same-object links
  // (relations, parentID). `where` ("task T: annotation A") must outlive the items. False when
  // the task cannot go on (the last error says why), or when the errors reach `errors_allowed`.
  bool items(const ExportTask& task, const ExportAnnotation& annotation, const std::string& where,
             std::size_t errors_allowed, std::vector<Item>& items, ReadFindings& found) const;
  // Every rectangle of any control (rectanglelabels, rectangle, a `labels` item on a rectangle)
  // as a box item, and with `polygons` every polygon (JSON exports) as its enclosing box (Item::
  // polygon); other region types are counted in found.other_regions. False on an error.
  bool rectangles(const ExportTask& task, const ExportAnnotation& annotation, const std::string& where,
                  std::vector<Item>& items, ReadFindings& found, bool polygons = false) const;

 private:
  class Results;  // the readers of one annotation's results (labelstudio_reader.cc)

  std::string file_;
  const LabelStudioMapping* map_;
  bool ignore_unknown_;
};

}  // namespace imdial::converters::ls
