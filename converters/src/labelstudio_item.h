// One result of a Label Studio annotation as the reader (labelstudio_reader.h) hands it to
// assembly (labelstudio_assemble.h): plain values, no JSON, so assembly can be tested on items
// written by hand.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/converters/labelstudio.h"

namespace imdial::converters::ls {

// One result item, reduced to what assembling a dialogue (and listing rectangles) needs; the
// same for JSON and JSON_MIN exports.
struct Item {
  enum class Kind { kBox, kText, kCategory, kLink } kind = Kind::kBox;
  // Its field path, built only for a message: "WHERE: result[INDEX]TAIL" (JSON), or `fixed`
  // (JSON_MIN). `where` is the annotation's, which outlives its items.
  const std::string* where = nullptr;
  std::size_t index = 0;
  const char* tail = "";
  std::string fixed;
  std::string path() const {
    return where ? *where + ": result[" + std::to_string(index) + "]" + tail : fixed;
  }
  std::string region;      // result id (kBox, kCategory); for a box without one, "#INDEX"
  bool anonymous = false;  // kBox: the export gives no id (`region` is made up)
  std::string_view from_name;  // kBox: the control; points into the task's JSON
  std::string_view to_name;    // kBox (rectangles()): the image object it is drawn on; "" if not given
  bool polygon = false;        // kBox (rectangles(polygons)): a polygon's enclosing box
  std::vector<std::string> labels;
  bool has_geometry = false;
  double x = 0, y = 0, w = 0, h = 0, rotation = 0;  // percent, degrees
  std::optional<Size> size;       // original_width/height
  std::vector<std::string> text;  // kText, kCategory
  TextRole role;                  // kText
  std::string from, to;           // kLink (region ids)
  std::optional<std::array<double, 4>> category_geometry;  // JSON_MIN: category matched by geometry
};

// Who made an annotation: the record's id suffix and source.
struct AnnotationMeta {
  std::string id;  // as written; "#INDEX" when missing; "" for a JSON_MIN record without one
  bool prediction = false;
  std::optional<SourceValue> annotator;  // completed_by's email, else its id
};

// A repaired defect: counted by `kind` in the report, `detail` names where ("task 17: ...").
struct Warning {
  std::string kind;
  std::string detail;
  friend bool operator==(const Warning&, const Warning&) = default;
};

}  // namespace imdial::converters::ls
