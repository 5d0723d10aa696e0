// The keys of Label Studio result objects that the reader (labelstudio_reader.cc) reads, each
// found in one pass over the object.
#pragma once

#include <array>
#include <string_view>

#include <simdjson.h>

namespace imdial::converters::ls {

// The keys of a result object that are read, found in one pass over the object (at_key scans
// the keys again on every call, and a result is asked for up to a dozen). As with at_key, the
// first of a repeated key wins.
struct ResultKeyTable {
  enum Key { kType, kFromName, kToName, kId, kValue, kImageRotation, kOriginalWidth, kOriginalHeight, kParentId,
             kFromId, kToId, kLabels, kCount };
  static int slot(std::string_view key) {
    auto is = [&](std::string_view name, Key k) { return key == name ? static_cast<int>(k) : -1; };
    switch (key.size()) {
      case 2: return is("id", kId);
      case 4: return is("type", kType);
      case 5: return key[0] == 'v' ? is("value", kValue) : is("to_id", kToId);
      case 6: return is("labels", kLabels);
      case 7: return key[0] == 't' ? is("to_name", kToName) : is("from_id", kFromId);
      case 8: return is("parentID", kParentId);
      case 9: return is("from_name", kFromName);
      case 14: return key[0] == 'i' ? is("image_rotation", kImageRotation) : is("original_width", kOriginalWidth);
      case 15: return is("original_height", kOriginalHeight);
      default: return -1;
    }
  }
};
// The keys of a result's value (and of a JSON_MIN box).
struct ValueKeyTable {
  enum Key { kX, kY, kWidth, kHeight, kRotation, kRectangleLabels, kLabels, kText, kChoices, kPoints, kPolygonLabels,
             kCount };
  static int slot(std::string_view key) {
    auto is = [&](std::string_view name, Key k) { return key == name ? static_cast<int>(k) : -1; };
    switch (key.size()) {
      case 1: return key[0] == 'x' ? kX : key[0] == 'y' ? kY : -1;
      case 4: return is("text", kText);
      case 5: return is("width", kWidth);
      case 6: return key[0] == 'h' ? is("height", kHeight) : key[0] == 'p' ? is("points", kPoints) : is("labels", kLabels);
      case 7: return is("choices", kChoices);
      case 13: return is("polygonlabels", kPolygonLabels);
      case 8: return is("rotation", kRotation);
      case 15: return is("rectanglelabels", kRectangleLabels);
      default: return -1;
    }
  }
};

template <class Table>
class ObjectKeys : public Table {
 public:
  using Key = typename Table::Key;
  explicit ObjectKeys(simdjson::dom::object o) {
    for (auto field : o) {
      const int k = Table::slot(field.key);
      if (k >= 0 && !found_[k]) {
        found_[k] = true;
        values_[k] = field.value;
      }
    }
  }
  bool get(Key k, simdjson::dom::element& out) const {
    if (!found_[k]) return false;
    out = values_[k];
    return true;
  }
  // False when missing or not a string.
  bool string(Key k, std::string_view& out) const { return found_[k] && values_[k].get(out) == simdjson::SUCCESS; }
  // "" when missing or not a string.
  std::string_view string_or_empty(Key k) const {
    std::string_view s;
    return string(k, s) ? s : std::string_view();
  }

 private:
  std::array<simdjson::dom::element, Table::kCount> values_{};
  std::array<bool, Table::kCount> found_{};
};
using ResultKeys = ObjectKeys<ResultKeyTable>;
using ValueKeys = ObjectKeys<ValueKeyTable>;

}  // namespace imdial::converters::ls
