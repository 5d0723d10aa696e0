// Reading a Label Studio task and its results (labelstudio_reader.h). The hot path reads
// simdjson's DOM directly and builds field paths only for messages.
#include "labelstudio_reader.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "labelstudio_keys.h"

namespace imdial::converters::ls {
namespace {

using simdjson::dom::array;
using simdjson::dom::element;
using simdjson::dom::object;

std::string type_of(element e) { return std::string(json_type_name(e)); }

bool is_rect_type(std::string_view t) { return t == "rectanglelabels" || t == "rectangle"; }
// Region types `boxes` counts without printing them.
bool is_region_type(std::string_view t) {
  return t.ends_with("labels") || t == "polygon" || t == "keypoint" || t == "ellipse" || t == "brush" || t == "rectangle";
}


}  // namespace

bool ExportAnnotation::empty() const { return result.get_array().value_unsafe().size() == 0; }

Status LabelStudioReader::task(element root, const TaskText& text, ExportTask& task) const {
  task = ExportTask{};
  task.root = root;
  task.offset = text.offset;
  task.index = text.index;
  if (!root.is_object()) {
    Error e = make_error("expected a task object, got " + type_of(root), "task " + std::to_string(text.index));
    e.file = file_;
    e.offset = static_cast<std::int64_t>(text.offset);
    return e;
  }
  if (root.at_key("id").get(task.id_element) == simdjson::SUCCESS) task.id = id_text(task.id_element);
  task.has_annotations = root.at_key("annotations").get(task.annotations) == simdjson::SUCCESS;
  if (!task.has_annotations) task.has_annotations = root.at_key("completions").get(task.annotations) == simdjson::SUCCESS;
  const bool has_data = root.at_key("data").get(task.data) == simdjson::SUCCESS;
  // No annotation list but task data: an import file (predictions only), not JSON_MIN.
  task.json_min = !task.has_annotations && !has_data;
  if (task.json_min) task.data = root;
  task.data_is_object = has_data && task.data.is_object();
  return {};
}

namespace {

// One annotation's (or prediction's) own keys; false with `error` set when it is malformed.
// `path` gives its field path, for messages only.
template <class Path>
bool read_annotation(element a, const Path& path, std::size_t index, bool prediction, ExportAnnotation& ann,
                     std::optional<Error>& error) {
  if (!a.is_object()) {
    error = make_error("expected an object, got " + type_of(a), path());
    return false;
  }
  element ide;
  std::optional<std::string> id;
  if (a.at_key("id").get(ide) == simdjson::SUCCESS) id = id_text(ide);
  ann.meta.id = id ? std::move(*id) : "#" + std::to_string(index);
  ann.meta.prediction = prediction;
  if (a.at_key("result").get(ann.result) != simdjson::SUCCESS || !ann.result.is_array()) {
    error = make_error("missing or not an array", path() + ".result");
    return false;
  }
  if (a.at_key("ground_truth").get(ann.ground_truth) != simdjson::SUCCESS) ann.ground_truth = false;
  if (a.at_key("updated_at").get(ann.updated_at) != simdjson::SUCCESS) ann.updated_at = {};
  if (a.at_key("created_at").get(ann.created_at) != simdjson::SUCCESS) ann.created_at = {};
  element by;
  if (a.at_key("completed_by").get(by) == simdjson::SUCCESS) {
    // An int user id (current exports) or {id, email, ...} (older builds).
    std::int64_t uid = 0;
    std::string_view email;
    if (by.get(uid) == simdjson::SUCCESS) ann.meta.annotator = uid;
    else if (by.is_object()) {
      if (by.at_key("email").get(email) == simdjson::SUCCESS && !email.empty()) ann.meta.annotator = std::string(email);
      else if (by.at_key("id").get(uid) == simdjson::SUCCESS) ann.meta.annotator = uid;
    }
  }
  return true;
}

}  // namespace

void LabelStudioReader::annotations(const ExportTask& task, const std::string& where, bool read_predictions,
                                    ExportAnnotations& out) const {
  auto fail = [&](std::optional<Error>& e) {
    e->file = file_;
    e->offset = static_cast<std::int64_t>(task.offset);
  };
  array list;
  if (task.has_annotations && task.annotations.get(list) != simdjson::SUCCESS) {
    out.error = make_error("expected an array, got " + type_of(task.annotations), where + ".annotations");
    fail(out.error);
    return;
  }
  std::size_t k = 0;
  if (task.has_annotations) {
    for (element a : list) {
      const std::size_t i = k++;
      ExportAnnotation ann;
      auto path = [&] { return where + ".annotations[" + std::to_string(i) + "]"; };
      if (!read_annotation(a, path, i, false, ann, out.error)) {
        fail(out.error);
        return;
      }
      if (a.at_key("was_cancelled").get(ann.was_cancelled) != simdjson::SUCCESS) ann.was_cancelled = false;
      out.list.push_back(std::move(ann));
    }
  }
  element preds;
  array plist;
  if (task.root.at_key("predictions").get(preds) == simdjson::SUCCESS && preds.get(plist) == simdjson::SUCCESS) {
    out.listed_predictions = plist.size();
    std::size_t pk = 0;
    for (element p : plist) {
      const std::size_t i = pk++;
      if (!read_predictions || p.is_number()) {  // snapshot exports list prediction ids only
        ++out.ignored_predictions;
        continue;
      }
      ExportAnnotation ann;
      auto path = [&] { return where + ".predictions[" + std::to_string(i) + "]"; };
      if (!read_annotation(p, path, i, true, ann, out.error)) {
        fail(out.error);
        return;
      }
      out.list.push_back(std::move(ann));
    }
  }
  element drafts;
  if (task.root.at_key("drafts").get(drafts) == simdjson::SUCCESS && drafts.is_array())
    out.drafts = drafts.get_array().value_unsafe().size();
}

ExportAnnotation LabelStudioReader::json_min_annotation(const ExportTask& task) const {
  ExportAnnotation ann;
  ann.result = task.root;
  element aid;
  if (task.root.at_key("annotation_id").get(aid) == simdjson::SUCCESS) ann.meta.id = id_text(aid).value_or("");
  element by;
  if (task.root.at_key("annotator").get(by) == simdjson::SUCCESS) {
    std::int64_t uid = 0;
    std::string_view email;
    if (by.get(uid) == simdjson::SUCCESS) ann.meta.annotator = uid;
    else if (by.get(email) == simdjson::SUCCESS) ann.meta.annotator = std::string(email);
  }
  return ann;
}

// The readers of one annotation's results. Each takes its field path as a callable, called only
// for a message; a false return means an error was added to found.errors.
class LabelStudioReader::Results {
 public:
  Results(const LabelStudioReader& reader, const ExportTask& task, const ExportAnnotation& annotation,
          const std::string& where, std::vector<Item>& items, ReadFindings& found)
      : r_(reader), task_(task), ann_(annotation), where_(where), items_(items), found_(found) {}

  // JSON: the mapping's controls.
  bool mapped() {
    const LabelStudioMapping& map = *r_.map_;
    return each_result([&](std::size_t i, const ResultKeys& keys, const auto& path) {
      using K = ResultKeys::Key;
      const std::string_view type = keys.string_or_empty(K::kType);
      std::string_view from_name, id = keys.string_or_empty(K::kId);
      if (type == "relation") {
        Item it = at(Item::Kind::kLink, i);
        std::string_view from, to;
        if (!keys.string(K::kFromId, from) || !keys.string(K::kToId, to))
          return error(it.path(), "relation without from_id/to_id");
        it.from = from;
        it.to = to;
        element labels;
        if (keys.get(K::kLabels, labels) && !map.link_relations.empty()) {
          std::vector<std::string> l;
          if (!strings_of(labels, l, [&] { return it.path() + ".labels"; })) return false;
          const bool linking = l.empty() || std::any_of(l.begin(), l.end(), [&](const std::string& s) {
            return std::find(map.link_relations.begin(), map.link_relations.end(), s) != map.link_relations.end();
          });
          if (!linking) {
            if (!r_.ignore_unknown_)
              return error(it.path() + ".labels", "relation label '" + (l.empty() ? "" : l[0]) +
                                                      "' is not a link in the mapping (link_relations); see --ignore-unknown");
            return true;
          }
        }
        items_.push_back(std::move(it));
        return true;
      }
      if (!keys.string(K::kFromName, from_name)) return error(path() + ".from_name", "missing");
      element value;
      if (!keys.get(K::kValue, value) || !value.is_object()) return error(path() + ".value", "missing or not an object");
      if (from_name == map.box_control) {
        if (type != "rectanglelabels" && type != "rectangle" && type != "labels")
          return error(path() + ".type", "'" + std::string(type) + "' for the box control '" + std::string(from_name) +
                                             "' (expected rectanglelabels)");
        const std::string_view to_name = keys.string_or_empty(K::kToName);
        if (to_name != map.image_tag)
          return error(path() + ".to_name", "'" + std::string(to_name) + "' is not the image tag '" + map.image_tag + "'");
        std::int64_t image_rotation = 0;
        element ir;
        if (keys.get(K::kImageRotation, ir)) {
          double d = 0;
          if (ir.get(d) != simdjson::SUCCESS && ir.get(image_rotation) != simdjson::SUCCESS) image_rotation = 0;
          else image_rotation = static_cast<std::int64_t>(std::lround(d));
          if (image_rotation % 360 != 0)
            return error(path() + ".image_rotation", std::to_string(image_rotation) +
                                                         " degrees: the image was turned in the editor (rotateControl); "
                                                         "coordinates are then not in the image's frame");
        }
        Item it = box_at(i, id, from_name);
        if (!box(keys, value, type, it)) return false;
        std::string_view parent;
        if (keys.string(K::kParentId, parent) && !parent.empty()) {
          Item link = at(Item::Kind::kLink, i);
          link.tail = ".parentID";
          link.from = it.region;
          link.to = parent;
          items_.push_back(std::move(it));
          items_.push_back(std::move(link));
        } else {
          items_.push_back(std::move(it));
        }
        return true;
      }
      if (const TextRole* role = map.text_role_of(from_name)) {
        Item it = at(Item::Kind::kText, i);
        it.role = *role;
        element text;
        if (value.at_key("text").get(text) != simdjson::SUCCESS)
          return error(it.path() + ".value.text", "missing (" + std::string(from_name) + " is a TextArea in the mapping)");
        if (!strings_of(text, it.text, [&] { return it.path() + ".value.text"; })) return false;
        items_.push_back(std::move(it));
        return true;
      }
      if (!map.category_control.empty() && from_name == map.category_control) {
        Item it = at(Item::Kind::kCategory, i);
        it.region = id;
        element text;
        if (value.at_key("text").get(text) != simdjson::SUCCESS && value.at_key("choices").get(text) != simdjson::SUCCESS)
          return error(it.path() + ".value", "a category needs text or choices");
        if (!strings_of(text, it.text, [&] { return it.path() + ".value"; })) return false;
        if (id.empty()) return error(it.path() + ".id", "a category must belong to a region (perRegion, same id as its box)");
        items_.push_back(std::move(it));
        return true;
      }
      if (std::find(map.ignore.begin(), map.ignore.end(), from_name) != map.ignore.end()) return true;
      if (r_.ignore_unknown_) {
        found_.skipped.push_back({*task_.id, ann_.meta.id, std::string(id),
                                  "unknown control '" + std::string(from_name) + "' (" + std::string(type) + ")"});
        return true;
      }
      return error(path() + ".from_name", "unknown control '" + std::string(from_name) + "' (type " + std::string(type) +
                                              ") not in the mapping; see --mapping or --ignore-unknown");
    });
  }

  // JSON_MIN: one flat record per annotation; single values are bare strings, no region ids.
  bool mapped_json_min(std::size_t errors_allowed) {
    const LabelStudioMapping& map = *r_.map_;
    const std::string task_where = "task " + *task_.id;
    for (auto field : object(ann_.result.get_object().value_unsafe())) {
      const std::string key(field.key);
      const std::string path = where_ + "." + key;
      auto at_path = [&] { return path; };
      if (key == map.box_control) {
        array list;
        if (field.value.get(list) != simdjson::SUCCESS)
          return error(path, "expected a list of boxes, got " + type_of(field.value));
        std::size_t k = 0;
        for (element v : list) {
          if (!json_min_box(v, path, k++, field.key)) return false;
        }
      } else if (const TextRole* role = map.text_role_of(key)) {
        Item it;
        it.kind = Item::Kind::kText;
        it.fixed = path;
        it.role = *role;
        array list;
        if (field.value.get(list) == simdjson::SUCCESS) {
          for (element v : list) {
            element text;
            if (v.is_object() && v.at_key("text").get(text) == simdjson::SUCCESS) {
              if (!strings_of(text, it.text, at_path)) return false;
            } else if (!strings_of(v, it.text, at_path)) {
              return false;
            }
          }
        } else if (!strings_of(field.value, it.text, at_path)) {
          return false;
        }
        items_.push_back(std::move(it));
      } else if (!map.category_control.empty() && key == map.category_control) {
        array list;
        if (field.value.get(list) == simdjson::SUCCESS) {
          for (element v : list) {
            Item it;
            it.kind = Item::Kind::kCategory;
            it.fixed = path;
            element text;
            Item g;
            // A failing strings_of or geometry adds its error, and the category is dropped too.
            if (v.is_object() &&
                (v.at_key("text").get(text) == simdjson::SUCCESS || v.at_key("choices").get(text) == simdjson::SUCCESS) &&
                strings_of(text, it.text, at_path) && geometry(v, g, at_path)) {
              it.category_geometry = std::array<double, 4>{g.x, g.y, g.w, g.h};
              items_.push_back(std::move(it));
            } else {
              if (found_.errors.size() >= errors_allowed) return false;
              found_.warnings.push_back({"JSON_MIN category without geometry dropped (cannot tell its box)", task_where});
            }
          }
        } else {
          found_.warnings.push_back({"JSON_MIN category without geometry dropped (cannot tell its box)", task_where});
        }
      }
      // Other keys are task data (JSON_MIN copies task.data) or metadata.
    }
    return true;
  }

  // JSON: every rectangle, whatever its control, and with `polygons` every polygon as the box
  // enclosing its points.
  bool rectangles(bool polygons) {
    return each_result([&](std::size_t i, const ResultKeys& keys, const auto& path) {
      using K = ResultKeys::Key;
      const std::string_view type = keys.string_or_empty(K::kType);
      const bool polygon = polygons && (type == "polygonlabels" || type == "polygon");
      if (!is_rect_type(type) && type != "labels" && !polygon) {
        if (is_region_type(type)) ++found_.other_regions[std::string(type)];
        return true;
      }
      element value;
      if (!keys.get(K::kValue, value) || !value.is_object()) return error(path() + ".value", "missing or not an object");
      Item it = box_at(i, keys.string_or_empty(K::kId), keys.string_or_empty(K::kFromName));
      it.to_name = keys.string_or_empty(K::kToName);
      if (!(polygon ? polygon_box(keys, value, it) : box(keys, value, type, it))) return false;
      items_.push_back(std::move(it));
      return true;
    });
  }

  // JSON_MIN: the rectangles of every key holding a list of them.
  bool rectangles_json_min() {
    for (auto field : object(ann_.result.get_object().value_unsafe())) {
      array list;
      if (field.value.get(list) != simdjson::SUCCESS) continue;
      const std::string path = where_ + "." + std::string(field.key);
      std::size_t k = 0;
      for (element v : list) {
        if (!v.is_object()) break;
        const std::size_t i = k++;
        if (v.at_key("rectanglelabels").error() != simdjson::SUCCESS) continue;
        if (!json_min_box(v, path, i, field.key)) return false;
      }
    }
    return true;
  }

 private:
  // fn(index, keys, path) for each result of a JSON annotation, in order, while it returns true;
  // a result that is not an object is an error.
  template <class Fn>
  bool each_result(const Fn& fn) {
    std::size_t k = 0;
    for (element e : array(ann_.result.get_array().value_unsafe())) {
      const std::size_t i = k++;
      auto path = [&] { return where_ + ": result[" + std::to_string(i) + "]"; };
      if (!e.is_object()) return error(path(), "expected an object, got " + type_of(e));
      if (!fn(i, ResultKeys(object(e.get_object().value_unsafe())), path)) return false;
    }
    return true;
  }

  bool error(std::string field, std::string message) {
    Error e = make_error(std::move(message), std::move(field));
    e.file = r_.file_;
    e.offset = static_cast<std::int64_t>(task_.offset);
    found_.errors.push_back(std::move(e));
    return false;
  }

  Item at(Item::Kind kind, std::size_t index) const {
    Item it;
    it.kind = kind;
    it.where = &where_;
    it.index = index;
    return it;
  }
  Item box_at(std::size_t index, std::string_view id, std::string_view from_name) const {
    Item it = at(Item::Kind::kBox, index);
    it.anonymous = id.empty();
    it.region = it.anonymous ? "#" + std::to_string(index) : std::string(id);
    it.from_name = from_name;
    return it;
  }

  // The labels of a region's value: its own control's key (`own`, e.g. rectanglelabels) and a
  // `labels` item's.
  bool labels(const ValueKeys& vkeys, ValueKeys::Key own, const char* own_name, Item& it) {
    for (const auto& [key, name] : {std::pair{own, own_name}, std::pair{ValueKeys::kLabels, "labels"}}) {
      element l;
      if (vkeys.get(key, l) && !strings_of(l, it.labels, [&] { return it.path() + ".value." + name; })) return false;
    }
    return true;
  }

  // A box result's labels and, unless it is a `labels` item without geometry, its rectangle and
  // the image size.
  bool box(const ResultKeys& keys, element value, std::string_view type, Item& it) {
    const ValueKeys vkeys(object(value.get_object().value_unsafe()));
    if (!labels(vkeys, ValueKeys::kRectangleLabels, "rectanglelabels", it)) return false;
    element has_x;
    if (type == "labels" && !vkeys.get(ValueKeys::kX, has_x)) return true;
    auto box_path = [&] { return it.path(); };
    if (!geometry(vkeys, it, box_path)) return false;
    element w, h;
    const bool hw = keys.get(ResultKeys::kOriginalWidth, w), hh = keys.get(ResultKeys::kOriginalHeight, h);
    return original_size(hw, w, hh, h, it, box_path);
  }

  // A polygon result as the box enclosing its points (percent, like a rectangle's x, y, width,
  // height), its labels and the image size.
  bool polygon_box(const ResultKeys& keys, element value, Item& it) {
    const ValueKeys vkeys(object(value.get_object().value_unsafe()));
    if (!labels(vkeys, ValueKeys::kPolygonLabels, "polygonlabels", it)) return false;
    element points;
    array list;
    if (!vkeys.get(ValueKeys::kPoints, points) || points.get(list) != simdjson::SUCCESS || list.size() == 0)
      return error(it.path() + ".value.points", "missing, not a list or empty");
    double lo[2] = {0, 0}, hi[2] = {0, 0};
    std::size_t k = 0;
    for (element p : list) {
      array xy;
      double v[2];
      if (p.get(xy) != simdjson::SUCCESS || xy.size() != 2 || !xy.at(0).is_number() || !xy.at(1).is_number() ||
          xy.at(0).get(v[0]) != simdjson::SUCCESS || xy.at(1).get(v[1]) != simdjson::SUCCESS)
        return error(it.path() + ".value.points[" + std::to_string(k) + "]", "expected [x, y] in percent");
      for (int a = 0; a < 2; ++a) {
        lo[a] = k == 0 ? v[a] : std::min(lo[a], v[a]);
        hi[a] = k == 0 ? v[a] : std::max(hi[a], v[a]);
      }
      ++k;
    }
    it.x = lo[0];
    it.y = lo[1];
    it.w = hi[0] - lo[0];
    it.h = hi[1] - lo[1];
    it.polygon = true;
    it.has_geometry = true;
    element w, h;
    const bool hw = keys.get(ResultKeys::kOriginalWidth, w), hh = keys.get(ResultKeys::kOriginalHeight, h);
    return original_size(hw, w, hh, h, it, [&] { return it.path(); });
  }

  // A JSON_MIN box: labels, rectangle and image size in one object.
  bool json_min_box(element v, const std::string& path, std::size_t k, std::string_view from_name) {
    const std::string ipath = path + "[" + std::to_string(k) + "]";
    Item it;
    it.kind = Item::Kind::kBox;
    it.fixed = ipath;
    it.region = "#" + std::to_string(k);
    it.anonymous = true;
    it.from_name = from_name;
    element l;
    auto at = [&] { return ipath; };
    if (v.at_key("rectanglelabels").get(l) == simdjson::SUCCESS && !strings_of(l, it.labels, at)) return false;
    if (!geometry(v, it, at)) return false;
    element w, h;
    const bool hw = v.at_key("original_width").get(w) == simdjson::SUCCESS;
    const bool hh = v.at_key("original_height").get(h) == simdjson::SUCCESS;
    if (!original_size(hw, w, hh, h, it, at)) return false;
    items_.push_back(std::move(it));
    return true;
  }

  // The geometry keys of a rectangle value.
  template <class Path>
  bool geometry(element value, Item& item, const Path& path) {
    if (!value.is_object()) return error(path() + ".value.x", "missing");
    return geometry(ValueKeys(object(value.get_object().value_unsafe())), item, path);
  }
  template <class Path>
  bool geometry(const ValueKeys& value, Item& item, const Path& path) {
    using K = ValueKeys::Key;
    const char* names[] = {"x", "y", "width", "height"};
    const K keys[] = {K::kX, K::kY, K::kWidth, K::kHeight};
    double* dst[] = {&item.x, &item.y, &item.w, &item.h};
    for (int k = 0; k < 4; ++k) {
      element v;
      const bool found = value.get(keys[k], v);
      if (!found || !v.is_number() || v.get(*dst[k]) != simdjson::SUCCESS)
        return error(path() + ".value." + names[k], !found ? "missing" : "expected a number, got " + type_of(v));
    }
    element rot;
    if (value.get(K::kRotation, rot)) {
      if (!rot.is_number() || rot.get(item.rotation) != simdjson::SUCCESS)
        return error(path() + ".value.rotation", "expected a number, got " + type_of(rot));
    }
    item.has_geometry = true;
    return true;
  }

  // original_width/height from the two values when present (both or neither).
  template <class Path>
  bool original_size(bool hw, element w, bool hh, element h, Item& item, const Path& path) {
    hw = hw && !w.is_null();
    hh = hh && !h.is_null();
    if (!hw && !hh) return true;  // filled from the decoded image later
    std::int64_t W = 0, H = 0;
    constexpr std::int64_t kMax = std::numeric_limits<int>::max();
    const bool w_ok = hw && w.get(W) == simdjson::SUCCESS && W > 0 && W <= kMax;
    const bool h_ok = hh && h.get(H) == simdjson::SUCCESS && H > 0 && H <= kMax;
    if (!w_ok || !h_ok)
      return error(path() + (w_ok ? ".original_height" : ".original_width"), "expected a positive integer pixel size");
    item.size = Size{static_cast<int>(W), static_cast<int>(H)};
    return true;
  }

  template <class Path>
  bool strings_of(element v, std::vector<std::string>& out, const Path& path) {
    std::string_view s;
    if (v.get(s) == simdjson::SUCCESS) {  // JSON_MIN writes single entries bare
      out.emplace_back(s);
      return true;
    }
    array a;
    if (v.get(a) != simdjson::SUCCESS) return error(path(), "expected a list of strings, got " + type_of(v));
    std::size_t i = 0;
    for (element e : a) {
      array nested;  // Choices with allowNested: a list of lists
      if (e.get(nested) == simdjson::SUCCESS) {
        for (element n : nested)
          if (n.get(s) == simdjson::SUCCESS) out.emplace_back(s);
        ++i;
        continue;
      }
      if (e.get(s) != simdjson::SUCCESS) return error(path() + "[" + std::to_string(i) + "]", "expected a string, got " + type_of(e));
      out.emplace_back(s);
      ++i;
    }
    return true;
  }

  const LabelStudioReader& r_;
  const ExportTask& task_;
  const ExportAnnotation& ann_;
  const std::string& where_;
  std::vector<Item>& items_;
  ReadFindings& found_;
};

bool LabelStudioReader::items(const ExportTask& task, const ExportAnnotation& annotation, const std::string& where,
                              std::size_t errors_allowed, std::vector<Item>& items, ReadFindings& found) const {
  Results r(*this, task, annotation, where, items, found);
  return task.json_min ? r.mapped_json_min(errors_allowed) : r.mapped();
}

bool LabelStudioReader::rectangles(const ExportTask& task, const ExportAnnotation& annotation, const std::string& where,
                                   std::vector<Item>& items, ReadFindings& found, bool polygons) const {
  Results r(*this, task, annotation, where, items, found);
  return task.json_min ? r.rectangles_json_min() : r.rectangles(polygons);
}

}  // namespace imdial::converters::ls
