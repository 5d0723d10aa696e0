// Ingest: Label Studio JSON / JSON_MIN export -> IM-Dial records (converters/LABELSTUDIO.md).
// The hot path reads simdjson's DOM directly and builds field paths only for messages.
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <future>
#include <memory>
#include <mutex>
#include <thread>
#include <numeric>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/image.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/formats/ordered_pool.h"
#include "labelstudio_internal.h"

namespace imdial::converters {

Result<AnnotationChoice> parse_annotation_choice(std::string_view text) {
  if (text == "single") return AnnotationChoice::kSingle;
  if (text == "latest") return AnnotationChoice::kLatest;
  if (text == "ground-truth") return AnnotationChoice::kGroundTruth;
  if (text == "each") return AnnotationChoice::kEach;
  return make_error("unknown choice '" + std::string(text) + "' (expected single, latest, ground-truth or each)",
                    "--annotations");
}

Status IngestOptions::check() const {
  if (input.empty()) return make_error("no export file", "EXPORT");
  if (!images_dir.empty() && !std::filesystem::is_directory(images_dir))
    return make_error("'" + images_dir.string() + "' is not a folder", "--images");
  if (!clouds_dir.empty() && !std::filesystem::is_directory(clouds_dir))
    return make_error("'" + clouds_dir.string() + "' is not a folder", "--clouds");
  if (max_errors == 0) return make_error("must be at least 1", "max_errors");
  return {};
}

namespace {

using simdjson::dom::element;
using simdjson::dom::object;
using simdjson::dom::array;

constexpr double kPercentEps = 0.01;  // tolerance on [0, 100] (percent)

// One result item, reduced to what assembling a dialogue needs (shared by JSON and JSON_MIN).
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
  std::string region;  // result id (kBox, kCategory), "" when unknown
  std::vector<std::string> labels;
  bool has_geometry = false;
  double x = 0, y = 0, w = 0, h = 0, rotation = 0;
  std::optional<Size> size;
  std::vector<std::string> text;  // kText, kCategory
  TextRole role;                  // kText
  std::string from, to;           // kLink (region ids)
  std::optional<std::array<double, 4>> category_geometry;  // JSON_MIN: category matched by geometry
};

struct Annotation {
  element result;     // the result array (JSON) or the record (JSON_MIN)
  std::string id;
  bool prediction = false;
  bool ground_truth = false;
  std::string_view updated_at, created_at;  // into the task's DOM, which outlives the choice
  std::optional<SourceValue> annotator;
};

// Images by resolved path, shared by the worker threads. Each file is read and hashed once, by
// the first thread that needs it, while the others wait for it. Its decode (OpenCV, for the size
// after EXIF orientation) runs on a decoder thread of the cache's own: the first decode loads
// OpenCV's codecs (~0.15 s, formats/image_codecs.h), and on a worker it held up every worker.
// A record whose export gives the size is checked against the decoded size when it is committed
// (ImageCheck); one without waits for the decode.
class ImageCache {
 public:
  struct Image {
    std::string sha256;
    std::shared_future<Result<Size>> size;
  };
  using Entry = Result<std::shared_ptr<const Image>>;

  ~ImageCache() {
    {
      std::lock_guard lock(mu_);
      closing_ = true;
    }
    work_.notify_all();
    if (decoder_.joinable()) decoder_.join();
  }

  Entry get(const std::filesystem::path& path) {
    std::promise<Entry> promise;
    std::shared_future<Entry> result;
    bool mine = false;
    {
      std::lock_guard lock(mu_);
      auto [it, added] = images_.try_emplace(path.string());
      if (added) {
        it->second = promise.get_future().share();
        mine = true;
      }
      result = it->second;
    }
    if (mine) promise.set_value(read(path));
    return result.get();
  }

 private:
  struct Job {
    std::string bytes;
    std::filesystem::path path;
    std::promise<Result<Size>> size;
  };

  Entry read(const std::filesystem::path& path) {
    auto file = read_image_file(path);
    if (!file) return file.error();
    auto image = std::make_shared<Image>();
    image->sha256 = std::move(file->sha256);
    Job job{std::move(file->bytes), path, {}};
    image->size = job.size.get_future().share();
    {
      std::lock_guard lock(mu_);
      jobs_.push_back(std::move(job));
      if (!decoder_.joinable()) decoder_ = std::thread([this] { decode_all(); });
    }
    work_.notify_one();
    return std::shared_ptr<const Image>(std::move(image));
  }

  void decode_all() {
    std::unique_lock lock(mu_);
    while (true) {
      work_.wait(lock, [&] { return closing_ || !jobs_.empty(); });
      if (jobs_.empty()) return;
      Job job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      try {
        job.size.set_value(decoded_image_size(job.bytes, job.path));
      } catch (...) {  // the codecs cannot be loaded, or out of memory: whoever waits rethrows it
        job.size.set_exception(std::current_exception());
      }
      lock.lock();
    }
  }

  std::mutex mu_;
  std::condition_variable work_;
  std::unordered_map<std::string, std::shared_future<Entry>> images_;
  std::deque<Job> jobs_;
  bool closing_ = false;
  std::thread decoder_;
};

// A record's image size from the export, to be checked against the decoded image at commit.
struct ImageCheck {
  std::shared_ptr<const ImageCache::Image> image;
  Size size;          // what the export says
  std::string file;   // the record's image file, for the message
};

// Outcome of one annotation: a record, a skip (listed) or an error (rejected).
struct Outcome {
  std::optional<Record> record;
  std::optional<ImageCheck> check;
  std::string skip;
  std::optional<Error> error;
};

Outcome fail_outcome(Error error) {
  Outcome o;
  o.error = std::move(error);
  return o;
}
Outcome fail_outcome(std::string field, std::string message) {
  return fail_outcome(make_error(std::move(message), std::move(field)));
}

// "a, b, c": the paths a file reference was looked for at, for "not found" messages.
std::string tried_paths(const std::vector<std::filesystem::path>& candidates) {
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c.string();
  return tried;
}
Outcome skip_outcome(std::string reason) {
  Outcome o;
  o.skip = std::move(reason);
  return o;
}

std::string trim(std::string_view s) {
  auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  auto e = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(b, e - b + 1));
}

bool get_string(element e, std::string_view key, std::string& out) {
  std::string_view s;
  if (e.at_key(key).get(s) != simdjson::SUCCESS) return false;
  out.assign(s);
  return true;
}

std::string type_of(element e) { return std::string(json_type_name(e)); }

// The keys of a result object that ingest reads, found in one pass over the object (at_key scans
// the keys again on every call, and a result is asked for up to a dozen). As with at_key, the
// first of a repeated key wins.
// Region id -> index, for the few boxes of one annotation: a sorted vector of views into the
// items (which outlive it), not a hash map allocating a node per region. First insert wins.
class RegionIndex {
  template <class Entries>  // const or not
  static auto lower(Entries& entries, std::string_view id) {
    return std::lower_bound(entries.begin(), entries.end(), id, [](const auto& e, std::string_view k) { return e.first < k; });
  }

 public:
  std::pair<std::size_t, bool> emplace(std::string_view id, std::size_t value) {
    auto it = lower(entries_, id);
    if (it != entries_.end() && it->first == id) return {it->second, false};
    entries_.insert(it, {id, value});
    return {value, true};
  }
  const std::size_t* find(std::string_view id) const {
    auto it = lower(entries_, id);
    return it != entries_.end() && it->first == id ? &it->second : nullptr;
  }

 private:
  std::vector<std::pair<std::string_view, std::size_t>> entries_;
};

// A result's own keys.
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
  enum Key { kX, kY, kWidth, kHeight, kRotation, kRectangleLabels, kLabels, kText, kChoices, kCount };
  static int slot(std::string_view key) {
    auto is = [&](std::string_view name, Key k) { return key == name ? static_cast<int>(k) : -1; };
    switch (key.size()) {
      case 1: return key[0] == 'x' ? kX : key[0] == 'y' ? kY : -1;
      case 4: return is("text", kText);
      case 5: return is("width", kWidth);
      case 6: return key[0] == 'h' ? is("height", kHeight) : is("labels", kLabels);
      case 7: return is("choices", kChoices);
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
  explicit ObjectKeys(object o) {
    for (auto field : o) {
      const int k = Table::slot(field.key);
      if (k >= 0 && !found_[k]) {
        found_[k] = true;
        values_[k] = field.value;
      }
    }
  }
  bool get(Key k, element& out) const {
    if (!found_[k]) return false;
    out = values_[k];
    return true;
  }
  // False when missing or not a string.
  bool string(Key k, std::string_view& out) const {
    return found_[k] && values_[k].get(out) == simdjson::SUCCESS;
  }
  // "" when missing or not a string.
  std::string_view string_or_empty(Key k) const {
    std::string_view s;
    return string(k, s) ? s : std::string_view();
  }

 private:
  std::array<element, Table::kCount> values_{};
  std::array<bool, Table::kCount> found_{};
};
using ResultKeys = ObjectKeys<ResultKeyTable>;
using ValueKeys = ObjectKeys<ValueKeyTable>;

// A record made by a worker, committed (duplicate check, output, count) in task order by merge().
struct Emitted {
  std::string id;
  std::size_t line_begin = 0, line_size = 0;  // the formatted record and its newline, in BatchResult::lines
  std::optional<Record> record;   // with keep_records
  std::size_t errors_before = 0;  // errors of its batch before it: keeps the report's order
  std::uint64_t offset = 0;       // its task's, for the duplicate message
  std::string where;
  std::optional<ImageCheck> check;
};

// What a worker made of one batch of tasks.
struct BatchResult {
  IngestReport part;  // counts, skipped items, warnings and errors of these tasks only
  std::vector<Emitted> emitted;
  std::string lines;  // the emitted records, formatted, one per line
  bool stop = false;  // a task could not be parsed: the rest of the file cannot be trusted
};

class Ingester {
 public:
  // Each batch's findings go to `rep`, its records to `emitted` and their lines to `lines`.
  void set_output(IngestReport* rep, std::vector<Emitted>* emitted, std::string* lines) {
    rep_ = rep;
    emitted_ = emitted;
    lines_ = lines;
  }

  Ingester(const IngestOptions& opt, const LabelStudioMapping& map, std::string file, ImageCache& images)
      : opt_(opt), map_(map), file_(std::move(file)), images_(images) {
    if (!opt_.output.empty()) out_dir_ = std::filesystem::absolute(opt_.output).parent_path();
    else out_dir_ = std::filesystem::current_path();
  }

  // False to stop (too many errors).
  bool task(element root, const ls::TaskText& t) {
    ++rep_->tasks;
    object o;
    if (root.get(o) != simdjson::SUCCESS) {
      error(t, "task " + std::to_string(t.index), "expected a task object, got " + type_of(root));
      return more();
    }
    element ide;
    std::optional<std::string> id;
    if (root.at_key("id").get(ide) == simdjson::SUCCESS) id = ls::id_text(ide);
    if (!id) {
      error(t, "task " + std::to_string(t.index) + ".id", "missing, or neither an integer nor a string");
      return more();
    }
    const std::string where = "task " + *id;
    element anns;
    bool has_anns = root.at_key("annotations").get(anns) == simdjson::SUCCESS;
    if (!has_anns) has_anns = root.at_key("completions").get(anns) == simdjson::SUCCESS;  // before LS 1.0
    // No annotation list but task data: an import file (predictions only), not JSON_MIN.
    if (!has_anns && root.at_key("data").error() != simdjson::SUCCESS) return json_min(root, t, *id, ide);
    element data;
    if (root.at_key("data").get(data) != simdjson::SUCCESS || !data.is_object()) {
      error(t, where + ".data", "missing or not an object");
      return more();
    }
    std::vector<Annotation> usable;
    std::size_t cancelled = 0, empty = 0;
    array list;
    if (has_anns && anns.get(list) != simdjson::SUCCESS) {
      error(t, where + ".annotations", "expected an array, got " + type_of(anns));
      return more();
    }
    std::size_t k = 0;
    if (has_anns) for (element a : list) {
      const std::size_t i = k++;
      Annotation ann;
      if (!read_annotation(a, t, where + ".annotations[" + std::to_string(i) + "]", false, ann)) return more();
      bool was_cancelled = false;
      if (a.at_key("was_cancelled").get(was_cancelled) != simdjson::SUCCESS) was_cancelled = false;
      if (was_cancelled) {
        ++cancelled;
        skip(*id, ann.id, "", "cancelled annotation (was_cancelled)");
        continue;
      }
      if (ann.result.get_array().value_unsafe().size() == 0) {
        ++empty;
        skip(*id, ann.id, "", "empty annotation (no results)");
        continue;
      }
      usable.push_back(std::move(ann));
    }
    element preds;
    if (root.at_key("predictions").get(preds) == simdjson::SUCCESS) {
      array plist;
      if (preds.get(plist) == simdjson::SUCCESS) {
        std::size_t pk = 0;
        for (element p : plist) {
          const std::size_t i = pk++;
          if (!opt_.use_predictions || p.is_number()) {  // snapshot exports list prediction ids only
            ++rep_->ignored_predictions;
            continue;
          }
          Annotation ann;
          if (!read_annotation(p, t, where + ".predictions[" + std::to_string(i) + "]", true, ann)) return more();
          if (ann.result.get_array().value_unsafe().size() == 0) {
            skip(*id, ann.id, "", "empty prediction (no results)");
            continue;
          }
          usable.push_back(std::move(ann));
        }
      }
    }
    element drafts;
    if (root.at_key("drafts").get(drafts) == simdjson::SUCCESS && drafts.is_array())
      rep_->ignored_drafts += drafts.get_array().value_unsafe().size();
    if (usable.empty()) {
      std::string why = "no usable annotation";
      if (cancelled || empty)
        why += " (" + std::to_string(cancelled) + " cancelled, " + std::to_string(empty) + " empty)";
      else if (!opt_.use_predictions && root.at_key("predictions").get(preds) == simdjson::SUCCESS && preds.is_array() &&
               preds.get_array().value_unsafe().size() > 0)
        why += " (only predictions; see --use-predictions)";
      skip(*id, "", "", why);
      return true;
    }
    std::vector<const Annotation*> chosen;
    if (auto s = choose(usable, chosen); !s) {
      error(t, where + ": " + s.error().field, s.error().message);
      return more();
    }
    for (const Annotation* a : chosen) {
      const std::string awhere = where + ": " + (a->prediction ? "prediction " : "annotation ") + a->id;
      std::vector<Item>& items = items_;  // reused: its buffer grows once, not per task
      items.clear();
      task_id_ = *id;
      ann_id_ = a->id;
      if (!full_items(a->result, t, awhere, items)) return more();
      emit(assemble(items, data, *id, ide, *a, chosen.size() > 1, awhere), t, *id, a->id, awhere);
      if (!more()) return false;
    }
    return more();
  }

  bool more() const { return rep_->errors.size() < opt_.max_errors; }

 private:
  void error(const ls::TaskText& t, std::string field, std::string message) {
    Error e = make_error(std::move(message), std::move(field));
    e.file = file_;
    e.offset = static_cast<std::int64_t>(t.offset);
    rep_->errors.push_back(std::move(e));
  }
  void skip(std::string task, std::string annotation, std::string region, std::string reason) {
    rep_->skipped.push_back({std::move(task), std::move(annotation), std::move(region), std::move(reason)});
  }
  void warn(const std::string& kind, const std::string& detail) {
    ++rep_->warnings[kind];
    if (rep_->warning_details.size() < 100) rep_->warning_details.push_back(detail + ": " + kind);
  }

  bool read_annotation(element a, const ls::TaskText& t, const std::string& path, bool prediction, Annotation& ann) {
    if (!a.is_object()) {
      error(t, path, "expected an object, got " + type_of(a));
      return false;
    }
    element ide;
    std::optional<std::string> id;
    if (a.at_key("id").get(ide) == simdjson::SUCCESS) id = ls::id_text(ide);
    ann.id = id.value_or("#" + path.substr(path.rfind('[') + 1, path.size() - path.rfind('[') - 2));
    ann.prediction = prediction;
    if (a.at_key("result").get(ann.result) != simdjson::SUCCESS || !ann.result.is_array()) {
      error(t, path + ".result", "missing or not an array");
      return false;
    }
    if (a.at_key("ground_truth").get(ann.ground_truth) != simdjson::SUCCESS) ann.ground_truth = false;
    if (a.at_key("updated_at").get(ann.updated_at) != simdjson::SUCCESS) ann.updated_at = {};
    if (a.at_key("created_at").get(ann.created_at) != simdjson::SUCCESS) ann.created_at = {};
    element by;
    if (a.at_key("completed_by").get(by) == simdjson::SUCCESS) {
      // An int user id (current exports) or {id, email, ...} (older builds).
      std::int64_t uid = 0;
      if (by.get(uid) == simdjson::SUCCESS) ann.annotator = uid;
      else if (by.is_object()) {
        std::string email;
        if (get_string(by, "email", email) && !email.empty()) ann.annotator = email;
        else if (by.at_key("id").get(uid) == simdjson::SUCCESS) ann.annotator = uid;
      }
    }
    return true;
  }

  Status choose(const std::vector<Annotation>& usable, std::vector<const Annotation*>& chosen) {
    auto ids = [&](const std::vector<const Annotation*>& v) {
      std::string s;
      for (const auto* a : v) s += (s.empty() ? "" : ", ") + a->id;
      return s;
    };
    std::vector<const Annotation*> all;
    for (const auto& a : usable) all.push_back(&a);
    if (all.size() == 1 || opt_.annotations == AnnotationChoice::kEach) {
      chosen = all;
      return {};
    }
    switch (opt_.annotations) {
      case AnnotationChoice::kSingle:
        return make_error(std::to_string(all.size()) + " usable annotations (" + ids(all) +
                              "); choose with --annotations latest, ground-truth or each",
                          "annotations");
      case AnnotationChoice::kLatest: {
        auto key = [](const Annotation* a) { return a->updated_at.empty() ? a->created_at : a->updated_at; };
        for (const auto* a : all)
          if (key(a).empty())
            return make_error("annotation " + a->id + " has no updated_at or created_at; --annotations latest cannot order it",
                              "annotations");
        auto best = *std::max_element(all.begin(), all.end(), [&](auto* a, auto* b) { return key(a) < key(b); });
        std::vector<const Annotation*> tied;
        for (const auto* a : all)
          if (key(a) == key(best)) tied.push_back(a);
        if (tied.size() > 1)
          return make_error("annotations " + ids(tied) + " are equally latest (" + std::string(key(best)) +
                                "); choose with --annotations ground-truth or each",
                            "annotations");
        chosen = {best};
        return {};
      }
      case AnnotationChoice::kGroundTruth: {
        std::vector<const Annotation*> gt;
        for (const auto* a : all)
          if (a->ground_truth) gt.push_back(a);
        if (gt.size() != 1)
          return make_error(std::to_string(gt.size()) + " of " + std::to_string(all.size()) +
                                " usable annotations (" + ids(all) +
                                ") are marked ground_truth; --annotations ground-truth needs exactly one",
                            "annotations");
        chosen = gt;
        return {};
      }
      case AnnotationChoice::kEach: break;
    }
    chosen = all;
    return {};
  }

  // The readers below take the field path as a callable, called only for a message.
  // Reads the geometry keys of a rectangle value.
  template <class Path>
  bool geometry(element value, Item& item, const ls::TaskText& t, const Path& path) {
    if (!value.is_object()) {
      error(t, path() + ".value.x", "missing");
      return false;
    }
    return geometry(ValueKeys(object(value.get_object().value_unsafe())), item, t, path);
  }
  template <class Path>
  bool geometry(const ValueKeys& value, Item& item, const ls::TaskText& t, const Path& path) {
    using K = ValueKeys::Key;
    const char* names[] = {"x", "y", "width", "height"};
    const K keys[] = {K::kX, K::kY, K::kWidth, K::kHeight};
    double* dst[] = {&item.x, &item.y, &item.w, &item.h};
    for (int k = 0; k < 4; ++k) {
      element v;
      const bool found = value.get(keys[k], v);
      if (!found || !v.is_number() || v.get(*dst[k]) != simdjson::SUCCESS) {
        error(t, path() + ".value." + names[k], !found ? "missing" : "expected a number, got " + type_of(v));
        return false;
      }
    }
    element rot;
    if (value.get(K::kRotation, rot)) {
      if (!rot.is_number() || rot.get(item.rotation) != simdjson::SUCCESS) {
        error(t, path() + ".value.rotation", "expected a number, got " + type_of(rot));
        return false;
      }
    }
    item.has_geometry = true;
    return true;
  }

  template <class Path>
  bool original_size(element holder, Item& item, const ls::TaskText& t, const Path& path) {
    element w, h;
    const bool hw = holder.at_key("original_width").get(w) == simdjson::SUCCESS;
    const bool hh = holder.at_key("original_height").get(h) == simdjson::SUCCESS;
    return original_size(hw, w, hh, h, item, t, path);
  }
  // The same, from the two values when present.
  template <class Path>
  bool original_size(bool hw, element w, bool hh, element h, Item& item, const ls::TaskText& t, const Path& path) {
    hw = hw && !w.is_null();
    hh = hh && !h.is_null();
    if (!hw && !hh) return true;  // filled from the decoded image later
    std::int64_t W = 0, H = 0;
    if (!hw || !hh || w.get(W) != simdjson::SUCCESS || h.get(H) != simdjson::SUCCESS || W <= 0 || H <= 0) {
      error(t, path() + (hw ? ".original_height" : ".original_width"), "expected a positive integer pixel size");
      return false;
    }
    item.size = Size{static_cast<int>(W), static_cast<int>(H)};
    return true;
  }

  template <class Path>
  bool strings_of(element v, std::vector<std::string>& out, const ls::TaskText& t, const Path& path) {
    std::string_view s;
    if (v.get(s) == simdjson::SUCCESS) {  // JSON_MIN writes single entries bare
      out.emplace_back(s);
      return true;
    }
    array a;
    if (v.get(a) != simdjson::SUCCESS) {
      error(t, path(), "expected a list of strings, got " + type_of(v));
      return false;
    }
    std::size_t i = 0;
    for (element e : a) {
      array nested;  // Choices with allowNested: a list of lists
      if (e.get(nested) == simdjson::SUCCESS) {
        for (element n : nested)
          if (n.get(s) == simdjson::SUCCESS) out.emplace_back(s);
        ++i;
        continue;
      }
      if (e.get(s) != simdjson::SUCCESS) {
        error(t, path() + "[" + std::to_string(i) + "]", "expected a string, got " + type_of(e));
        return false;
      }
      out.emplace_back(s);
      ++i;
    }
    return true;
  }

  bool is_ignored(std::string_view control) const {
    return std::find(map_.ignore.begin(), map_.ignore.end(), control) != map_.ignore.end();
  }

  // The full JSON export's result list -> items.
  bool full_items(element result, const ls::TaskText& t, const std::string& where, std::vector<Item>& items) {
    std::size_t k = 0;
    for (element e : array(result.get_array().value_unsafe())) {
      const std::size_t i = k++;
      auto path = [&] { return where + ": result[" + std::to_string(i) + "]"; };
      if (!e.is_object()) {
        error(t, path(), "expected an object, got " + type_of(e));
        return false;
      }
      const ResultKeys keys(object(e.get_object().value_unsafe()));
      using K = ResultKeys::Key;
      const std::string_view type = keys.string_or_empty(K::kType);
      std::string_view from_name, id = keys.string_or_empty(K::kId);
      if (type == "relation") {
        Item it;
        it.kind = Item::Kind::kLink;
        it.where = &where;
        it.index = i;
        std::string_view from, to;
        if (!keys.string(K::kFromId, from) || !keys.string(K::kToId, to)) {
          error(t, it.path(), "relation without from_id/to_id");
          return false;
        }
        it.from = from;
        it.to = to;
        element labels;
        if (keys.get(K::kLabels, labels) && !map_.link_relations.empty()) {
          std::vector<std::string> l;
          if (!strings_of(labels, l, t, [&] { return it.path() + ".labels"; })) return false;
          const bool linking = l.empty() || std::any_of(l.begin(), l.end(), [&](const std::string& s) {
            return std::find(map_.link_relations.begin(), map_.link_relations.end(), s) != map_.link_relations.end();
          });
          if (!linking) {
            if (!opt_.ignore_unknown) {
              error(t, it.path() + ".labels", "relation label '" + (l.empty() ? "" : l[0]) +
                                                "' is not a link in the mapping (link_relations); see --ignore-unknown");
              return false;
            }
            continue;
          }
        }
        items.push_back(std::move(it));
        continue;
      }
      if (!keys.string(K::kFromName, from_name)) {
        error(t, path() + ".from_name", "missing");
        return false;
      }
      element value;
      if (!keys.get(K::kValue, value) || !value.is_object()) {
        error(t, path() + ".value", "missing or not an object");
        return false;
      }
      if (from_name == map_.box_control) {
        if (type != "rectanglelabels" && type != "rectangle" && type != "labels") {
          error(t, path() + ".type", "'" + std::string(type) + "' for the box control '" + std::string(from_name) +
                                         "' (expected rectanglelabels)");
          return false;
        }
        const std::string_view to_name = keys.string_or_empty(K::kToName);
        if (to_name != map_.image_tag) {
          error(t, path() + ".to_name", "'" + std::string(to_name) + "' is not the image tag '" + map_.image_tag + "'");
          return false;
        }
        std::int64_t image_rotation = 0;
        element ir;
        if (keys.get(K::kImageRotation, ir)) {
          double d = 0;
          if (ir.get(d) != simdjson::SUCCESS && ir.get(image_rotation) != simdjson::SUCCESS) image_rotation = 0;
          else image_rotation = static_cast<std::int64_t>(std::lround(d));
          if (image_rotation % 360 != 0) {
            error(t, path() + ".image_rotation", std::to_string(image_rotation) +
                                                     " degrees: the image was turned in the editor (rotateControl); "
                                                     "coordinates are then not in the image's frame");
            return false;
          }
        }
        Item it;
        it.kind = Item::Kind::kBox;
        it.where = &where;
        it.index = i;
        it.region = id.empty() ? "#" + std::to_string(i) : std::string(id);
        const ValueKeys vkeys(object(value.get_object().value_unsafe()));
        for (const auto& label_key : {std::pair{ValueKeys::kRectangleLabels, "rectanglelabels"},
                                      std::pair{ValueKeys::kLabels, "labels"}}) {
          element l;
          if (vkeys.get(label_key.first, l) &&
              !strings_of(l, it.labels, t, [&] { return it.path() + ".value." + label_key.second; }))
            return false;
        }
        element has_x;
        if (type != "labels" || vkeys.get(ValueKeys::kX, has_x)) {
          auto box_path = [&] { return it.path(); };
          if (!geometry(vkeys, it, t, box_path)) return false;
          element w, h;
          const bool hw = keys.get(K::kOriginalWidth, w), hh = keys.get(K::kOriginalHeight, h);
          if (!original_size(hw, w, hh, h, it, t, box_path)) return false;
        }
        std::string_view parent;
        if (keys.string(K::kParentId, parent) && !parent.empty()) {
          Item link;
          link.kind = Item::Kind::kLink;
          link.where = it.where;
          link.index = it.index;
          link.tail = ".parentID";
          link.from = it.region;
          link.to = parent;
          items.push_back(std::move(it));
          items.push_back(std::move(link));
        } else {
          items.push_back(std::move(it));
        }
        continue;
      }
      if (const TextRole* role = map_.text_role_of(from_name)) {
        Item it;
        it.kind = Item::Kind::kText;
        it.where = &where;
        it.index = i;
        it.role = *role;
        element text;
        if (value.at_key("text").get(text) != simdjson::SUCCESS) {
          error(t, it.path() + ".value.text", "missing (" + std::string(from_name) + " is a TextArea in the mapping)");
          return false;
        }
        if (!strings_of(text, it.text, t, [&] { return it.path() + ".value.text"; })) return false;
        items.push_back(std::move(it));
        continue;
      }
      if (!map_.category_control.empty() && from_name == map_.category_control) {
        Item it;
        it.kind = Item::Kind::kCategory;
        it.where = &where;
        it.index = i;
        it.region = id;
        element text;
        if (value.at_key("text").get(text) != simdjson::SUCCESS && value.at_key("choices").get(text) != simdjson::SUCCESS) {
          error(t, it.path() + ".value", "a category needs text or choices");
          return false;
        }
        if (!strings_of(text, it.text, t, [&] { return it.path() + ".value"; })) return false;
        if (id.empty()) {
          error(t, it.path() + ".id", "a category must belong to a region (perRegion, same id as its box)");
          return false;
        }
        items.push_back(std::move(it));
        continue;
      }
      if (is_ignored(from_name)) continue;
      if (opt_.ignore_unknown) {
        skip(task_id_, ann_id_, std::string(id), "unknown control '" + std::string(from_name) + "' (" + std::string(type) + ")");
        continue;
      }
      error(t, path() + ".from_name", "unknown control '" + std::string(from_name) + "' (type " + std::string(type) +
                                          ") not in the mapping; see --mapping or --ignore-unknown");
      return false;
    }
    return true;
  }

  // JSON_MIN: one flat record per annotation; single values are bare strings, no region ids.
  bool json_min(element root, const ls::TaskText& t, const std::string& id, element ide) {
    rep_->json_min = true;
    const std::string where = "task " + id;
    Annotation ann;
    ann.result = root;
    element aid;
    if (root.at_key("annotation_id").get(aid) == simdjson::SUCCESS) ann.id = ls::id_text(aid).value_or("");
    element by;
    if (root.at_key("annotator").get(by) == simdjson::SUCCESS) {
      std::int64_t uid = 0;
      std::string_view email;
      if (by.get(uid) == simdjson::SUCCESS) ann.annotator = uid;
      else if (by.get(email) == simdjson::SUCCESS) ann.annotator = std::string(email);
    }
    std::vector<Item> items;
    const std::string awhere = where + (ann.id.empty() ? "" : ": annotation " + ann.id);
    for (auto field : object(root.get_object().value_unsafe())) {
      const std::string key(field.key);
      const std::string path = awhere + "." + key;
      auto at_path = [&] { return path; };
      if (key == map_.box_control) {
        array list;
        if (field.value.get(list) != simdjson::SUCCESS) {
          error(t, path, "expected a list of boxes, got " + type_of(field.value));
          return more();
        }
        std::size_t k = 0;
        for (element v : list) {
          const std::string ipath = path + "[" + std::to_string(k) + "]";
          Item it;
          it.kind = Item::Kind::kBox;
          it.fixed = ipath;
          it.region = "#" + std::to_string(k++);
          element l;
          auto at = [&] { return ipath; };
          if (v.at_key("rectanglelabels").get(l) == simdjson::SUCCESS && !strings_of(l, it.labels, t, at)) return more();
          if (!geometry(v, it, t, at) || !original_size(v, it, t, at)) return more();
          items.push_back(std::move(it));
        }
      } else if (const TextRole* role = map_.text_role_of(key)) {
        Item it;
        it.kind = Item::Kind::kText;
        it.fixed = path;
        it.role = *role;
        array list;
        if (field.value.get(list) == simdjson::SUCCESS) {
          for (element v : list) {
            element text;
            if (v.is_object() && v.at_key("text").get(text) == simdjson::SUCCESS) {
              if (!strings_of(text, it.text, t, at_path)) return more();
            } else if (!strings_of(v, it.text, t, at_path)) {
              return more();
            }
          }
        } else if (!strings_of(field.value, it.text, t, at_path)) {
          return more();
        }
        items.push_back(std::move(it));
      } else if (!map_.category_control.empty() && key == map_.category_control) {
        array list;
        if (field.value.get(list) == simdjson::SUCCESS) {
          for (element v : list) {
            Item it;
            it.kind = Item::Kind::kCategory;
            it.fixed = path;
            element text;
            Item g;
            if (v.is_object() && (v.at_key("text").get(text) == simdjson::SUCCESS ||
                                  v.at_key("choices").get(text) == simdjson::SUCCESS) &&
                strings_of(text, it.text, t, at_path) && geometry(v, g, t, at_path)) {
              it.category_geometry = std::array<double, 4>{g.x, g.y, g.w, g.h};
              items.push_back(std::move(it));
            } else {
              if (!more()) return false;
              warn("JSON_MIN category without geometry dropped (cannot tell its box)", where);
            }
          }
        } else {
          warn("JSON_MIN category without geometry dropped (cannot tell its box)", where);
        }
      }
      // Other keys are task data (JSON_MIN copies task.data) or metadata.
    }
    element data = root;
    Outcome out = assemble(items, data, id, ide, ann, false, awhere);
    emit(std::move(out), t, id, ann.id, awhere);
    return more();
  }

  struct Region_ {
    std::vector<std::size_t> boxes;  // item indices
    std::vector<BoxRole> roles;
    std::size_t first = 0;
    Region region;
  };

  std::size_t find(std::vector<std::size_t>& parent, std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }

  struct ResolvedImage {
    std::string file;  // as the record names it
    std::shared_ptr<const ImageCache::Image> image;
  };
  // Resolution, the relative path and the decode happen once per distinct reference.
  // `where` + ": data." + the key names the field, in messages only.
  Result<ResolvedImage> image_info(const std::string& reference, const std::string& where) {
    if (auto hit = refs_.find(reference); hit != refs_.end()) return hit->second;
    std::filesystem::path resolved;
    auto image = resolve_image(reference, where + ": data." + map_.image_key, resolved);
    if (!image) return image.error();
    ResolvedImage r{record_image_file(resolved), *image};
    refs_.emplace(reference, r);
    return r;
  }

  ImageCache::Entry resolve_image(const std::string& reference, const std::string& field, std::filesystem::path& resolved) {
    auto cands = ls::image_candidates(reference, opt_.images_dir);
    for (const auto& c : cands) {
      std::error_code ec;
      if (std::filesystem::is_regular_file(c, ec)) {
        auto image = images_.get(c);  // each image opened once
        if (!image) return image.error();
        resolved = c;
        return image;
      }
    }
    return make_error("image '" + reference + "' not found under --images (tried " + tried_paths(cands) + ")", field);
  }

  // data[cloud_key]: absent = no cloud; otherwise a reference resolved like the image's (under
  // --clouds, else --images). The file must exist; it is read only by the grasp commands.
  Result<std::optional<CloudRef>> cloud_of(element data, const std::string& where) {
    element value;
    if (data.at_key(map_.cloud_key).get(value) != simdjson::SUCCESS || value.is_null()) return std::optional<CloudRef>{};
    const std::string field = where + ": data." + map_.cloud_key;
    std::string_view reference;
    if (value.get(reference) != simdjson::SUCCESS || reference.empty())
      return make_error("not a non-empty string (the point cloud reference), got " + type_of(value), field);
    CloudRef c;
    c.format = map_.cloud_format;
    c.intrinsics = map_.cloud_intrinsics;
    c.depth_scale = map_.cloud_depth_scale;
    const std::filesystem::path& dir = opt_.clouds_dir.empty() ? opt_.images_dir : opt_.clouds_dir;
    if (opt_.images_dir.empty() && opt_.clouds_dir.empty()) {
      c.file = ls::image_local_name(reference);
      return std::optional<CloudRef>{std::move(c)};
    }
    auto cands = ls::image_candidates(reference, dir);
    for (const auto& p : cands) {
      std::error_code ec;
      if (std::filesystem::is_regular_file(p, ec)) {
        c.file = record_image_file(p);
        return std::optional<CloudRef>{std::move(c)};
      }
    }
    return make_error("point cloud '" + std::string(reference) + "' not found under " +
                          (opt_.clouds_dir.empty() ? "--images" : "--clouds") + " (tried " + tried_paths(cands) + ")",
                      field);
  }

  std::string record_image_file(const std::filesystem::path& resolved) const {
    std::error_code ec;
    auto rel = std::filesystem::relative(std::filesystem::absolute(resolved), out_dir_, ec);
    return ec || rel.empty() ? resolved.string() : rel.generic_string();
  }

  Outcome assemble(std::vector<Item>& items, element data, const std::string& task_id, element task_id_e,
                   const Annotation& ann, bool several, const std::string& where) {
    // Image first: its size turns percent into pixels.
    std::string reference;
    if (!get_string(data, map_.image_key, reference) || reference.empty())
      return fail_outcome(where + ": data." + map_.image_key, "missing or not a string (the image reference)");
    Record rec;
    std::shared_ptr<const ImageCache::Image> image;
    if (!opt_.images_dir.empty()) {
      auto img = image_info(reference, where);
      if (!img) return fail_outcome(img.error());
      image = img->image;
      rec.image.file = img->file;
      rec.image.sha256 = image->sha256;
    } else {
      rec.image.file = ls::image_local_name(reference);
    }
    if (!map_.cloud_key.empty()) {
      auto cloud = cloud_of(data, where);
      if (!cloud) return fail_outcome(cloud.error());
      rec.cloud = std::move(*cloud);
    }
    // Regions: gather box parts by region id.
    std::vector<std::size_t> boxes;
    RegionIndex by_id;
    for (std::size_t i = 0; i < items.size(); ++i) {
      Item& it = items[i];
      if (it.kind != Item::Kind::kBox) continue;
      auto [first, fresh] = by_id.emplace(it.region, i);
      if (fresh) {
        boxes.push_back(i);
        continue;
      }
      Item& base = items[first];  // a `labels` item or a perRegion repeat of the same region
      for (auto& l : it.labels)
        if (std::find(base.labels.begin(), base.labels.end(), l) == base.labels.end()) base.labels.push_back(l);
      if (!base.has_geometry && it.has_geometry) {
        base.has_geometry = true;
        base.x = it.x, base.y = it.y, base.w = it.w, base.h = it.h, base.rotation = it.rotation, base.size = it.size;
      }
    }
    // Size: every region's original size must agree with each other and with the image.
    std::optional<Size> size;
    for (std::size_t b : boxes) {
      const Item& it = items[b];
      if (!it.size) continue;
      if (size && *size != *it.size)
        return fail_outcome(it.path() + ".original_width",
                            std::to_string(it.size->width) + "x" + std::to_string(it.size->height) +
                                " differs from " + std::to_string(size->width) + "x" + std::to_string(size->height) +
                                " given by another region of the same image");
      size = it.size;
    }
    std::optional<ImageCheck> check;
    std::optional<Size> decoded;
    if (image && size) {
      check = ImageCheck{image, *size, rec.image.file};  // at commit: the decode need not be done yet
    } else if (image) {
      const Result<Size>& d = image->size.get();  // the size is needed now
      if (!d) return fail_outcome(d.error());
      decoded = *d;
    }
    if (!size && decoded) {
      bool any_missing = std::any_of(boxes.begin(), boxes.end(), [&](std::size_t b) { return !items[b].size; });
      if (any_missing && !boxes.empty()) warn("original_width/height missing; decoded image size used", where);
      size = decoded;
    }
    if (!size) {
      if (!boxes.empty())
        return fail_outcome(items[boxes[0]].path() + ".original_width",
                            "missing, and no --images folder to read the image's size from");
      size = Size{0, 0};
    }
    rec.image.width = size->width;
    rec.image.height = size->height;

    // Roles per box, pixels.
    std::vector<std::vector<BoxRole>> roles(boxes.size());
    std::vector<Box> px(boxes.size());
    std::vector<bool> keep(boxes.size(), true);
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      Item& it = items[boxes[k]];
      for (const auto& l : it.labels) {
        const auto* r = map_.roles_of(l);
        if (!r) {
          if (!opt_.ignore_unknown)
            return fail_outcome(it.path() + ".value.rectanglelabels",
                                "unknown label '" + l + "' (not in the mapping); see --mapping or --ignore-unknown");
          skip(task_id, ann.id, it.region, "unknown label '" + l + "' ignored");
          continue;
        }
        for (const auto& role : *r)
          if (std::find(roles[k].begin(), roles[k].end(), role) == roles[k].end()) roles[k].push_back(role);
      }
      if (!it.has_geometry) return fail_outcome(it.path(), "labels for region '" + it.region + "' which has no rectangle");
      if (roles[k].empty()) {
        if (!opt_.ignore_unknown)
          return fail_outcome(it.path() + ".value", "box '" + it.region + "' has no label (expected one of the mapping's labels)");
        skip(task_id, ann.id, it.region, it.labels.empty() ? "box without a label" : "box with no known label skipped");
        keep[k] = false;
        continue;
      }
      // Range checks in percent, before any repair (LS #2702: values x100 when saved too early).
      auto out_of = [](double v) { return v < -kPercentEps || v > 100 + kPercentEps; };
      const char* bad = out_of(it.x) ? "x" : out_of(it.y) ? "y" : nullptr;
      if (!bad && it.rotation == 0) bad = out_of(it.x + it.w) ? "width" : out_of(it.y + it.h) ? "height" : nullptr;
      if (bad)
        return fail_outcome(it.path() + ".value." + bad,
                            "outside [0, 100] percent (x=" + std::to_string(it.x) + ", y=" + std::to_string(it.y) +
                                ", width=" + std::to_string(it.w) + ", height=" + std::to_string(it.h) + ")");
      if (it.w < 0 || it.h < 0) warn("negative width/height normalised", where + ": region " + it.region);
      if (it.rotation != 0) warn("rotated rectangle replaced by its enclosing axis-aligned box", where + ": region " + it.region);
      ls::PixelRect r = ls::percent_to_pixels(it.x, it.y, it.w, it.h, it.rotation, *size);
      Box b = r.box;
      const double ex = kPercentEps * size->width / 100, ey = kPercentEps * size->height / 100;
      if (b.x1 < -ex || b.y1 < -ey || b.x2 > size->width + ex || b.y2 > size->height + ey)
        return fail_outcome(it.path() + ".value", "the rotated rectangle leaves the image (" + to_string(b) + ")");
      Box c = clip(b, *size);
      if (c != b) {
        warn("box clipped to the image (within the 0.01 % tolerance)", where + ": region " + it.region);
        b = c;
      }
      if (opt_.round_pixels) b = {std::round(b.x1), std::round(b.y1), std::round(b.x2), std::round(b.y2)};
      if (!b.proper()) return fail_outcome(it.path() + ".value", "empty box (" + to_string(b) + ")");
      px[k] = b;
    }

    // Same-object links (relations, parentID) or, when there are none, IoU matching of the
    // redrawn stage boxes to the R_0 boxes.
    std::vector<std::size_t> parent(boxes.size());
    std::iota(parent.begin(), parent.end(), 0);
    RegionIndex index_of;
    for (std::size_t k = 0; k < boxes.size(); ++k)
      if (keep[k]) index_of.emplace(items[boxes[k]].region, k);
    bool has_links = false;
    for (const Item& it : items) {
      if (it.kind != Item::Kind::kLink) continue;
      const std::size_t *a = index_of.find(it.from), *b = index_of.find(it.to);
      if (!a || !b) return fail_outcome(it.path(), "links region '" + (!a ? it.from : it.to) + "', which has no box");
      has_links = true;
      parent[find(parent, *a)] = find(parent, *b);
    }
    auto primary = [&](std::size_t k) {
      return std::any_of(roles[k].begin(), roles[k].end(), [](const BoxRole& r) {
        return r.kind == BoxRole::Kind::kTarget || (r.kind == BoxRole::Kind::kCandidate && r.round == 0);
      });
    };
    if (!has_links) {
      for (std::size_t k = 0; k < boxes.size(); ++k) {
        if (!keep[k] || primary(k)) continue;
        double best = -1, second = -1;
        std::size_t best_j = 0, second_j = 0;
        for (std::size_t j = 0; j < boxes.size(); ++j) {
          if (!keep[j] || !primary(j)) continue;
          const double v = iou(px[k], px[j]);
          if (v > best) {
            second = best, second_j = best_j;
            best = v, best_j = j;
          } else if (v > second) {
            second = v, second_j = j;
          }
        }
        if (best >= map_.iou_threshold) {
          if (second >= map_.iou_threshold && best - second < 1e-9)
            return fail_outcome(items[boxes[k]].path(), "box '" + items[boxes[k]].region + "' matches the R_0 boxes '" +
                                                          items[boxes[best_j]].region + "' and '" +
                                                          items[boxes[second_j]].region + "' equally (IoU " +
                                                          std::to_string(best) + "); link it with a relation");
          parent[find(parent, k)] = find(parent, best_j);
        } else {
          warn("stage box matches no R_0 box (IoU below the threshold); kept as its own region",
               where + ": region " + items[boxes[k]].region);
        }
      }
    }
    // Regions in order of their first box.
    std::vector<Region_> regs;
    constexpr std::size_t kNone = static_cast<std::size_t>(-1);
    std::vector<std::size_t> reg_of_root(boxes.size(), kNone);  // roots are box indices
    std::vector<std::size_t> reg_of_box(boxes.size(), 0);
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      if (!keep[k]) continue;
      std::size_t& reg = reg_of_root[find(parent, k)];
      if (reg == kNone) {
        reg = regs.size();
        regs.emplace_back();
      }
      Region_& g = regs[reg];
      g.boxes.push_back(k);
      reg_of_box[k] = reg;
      for (const auto& r : roles[k])
        if (std::find(g.roles.begin(), g.roles.end(), r) == g.roles.end()) g.roles.push_back(r);
    }
    for (Region_& g : regs) {
      // The geometry of the region's first R_0 / target box, else its first box.
      auto it = std::find_if(g.boxes.begin(), g.boxes.end(), primary);
      g.region.box = px[it == g.boxes.end() ? g.boxes.front() : *it];
    }
    // Categories (per-region text areas / choices, same id as the box; JSON_MIN: same geometry).
    for (const Item& it : items) {
      if (it.kind != Item::Kind::kCategory) continue;
      std::optional<std::size_t> k;
      if (it.category_geometry) {
        for (std::size_t j = 0; j < boxes.size(); ++j) {
          const Item& b = items[boxes[j]];
          if (keep[j] && std::array<double, 4>{b.x, b.y, b.w, b.h} == *it.category_geometry) {
            k = j;
            break;
          }
        }
        if (!k) {
          warn("JSON_MIN category whose geometry matches no box dropped", where);
          continue;
        }
      } else {
        const std::size_t* f = index_of.find(it.region);
        if (!f) return fail_outcome(it.path() + ".id", "category for region '" + it.region + "', which has no box");
        k = *f;
      }
      std::string cat;
      for (const auto& s : it.text) cat += (cat.empty() ? "" : " ") + trim(s);
      Region& r = regs[reg_of_box[*k]].region;
      if (!r.category.empty() && r.category != cat) warn("two categories for one object; the first is kept", where);
      else r.category = cat;
    }
    // Texts.
    std::map<std::pair<int, int>, std::string> texts;  // (kind, round) -> text
    for (const Item& it : items) {
      if (it.kind != Item::Kind::kText) continue;
      std::string joined;
      std::size_t parts = 0;
      for (const auto& s : it.text) {
        std::string t = trim(s);
        if (t.empty()) continue;
        joined += (joined.empty() ? "" : " ") + t;
        ++parts;
      }
      if (parts > 1) warn("text area with several entries joined with spaces", where);
      std::string& dst = texts[{static_cast<int>(it.role.kind), it.role.round}];
      if (!dst.empty() && !joined.empty()) {
        warn("text area submitted twice; entries joined with spaces", where);
        dst += " " + joined;
      } else if (!joined.empty()) {
        dst = joined;
      }
    }
    auto text_of = [&](TextRole::Kind kind, int round) -> std::string {
      auto it = texts.find({static_cast<int>(kind), round});
      return it == texts.end() ? std::string() : it->second;
    };
    auto label_name = [&](BoxRole role) {
      for (const auto& [l, rs] : map_.labels)
        if (std::find(rs.begin(), rs.end(), role) != rs.end()) return "'" + l + "'";
      return to_string(role);
    };
    // The dialogue.
    for (const Region_& g : regs) rec.regions.push_back(g.region);
    std::vector<int> targets;
    int max_round = 0;
    for (std::size_t i = 0; i < regs.size(); ++i)
      for (const auto& r : regs[i].roles) {
        if (r.kind == BoxRole::Kind::kTarget) targets.push_back(static_cast<int>(i));
        if (r.kind == BoxRole::Kind::kCandidate && r.round == 0) rec.candidates.push_back(static_cast<int>(i));
        max_round = std::max(max_round, r.round);
      }
    for (const auto& [k, v] : texts) max_round = std::max(max_round, k.second);
    if (targets.size() > 1)
      return fail_outcome(where, std::to_string(targets.size()) + " target boxes (label " +
                                     label_name({BoxRole::Kind::kTarget, 0}) + "); a dialogue has one target");
    rec.utterance = text_of(TextRole::Kind::kUtterance, 0);
    if (rec.utterance.empty()) return skip_outcome("incomplete: no utterance (" + map_.text_control_for({}) + ")");
    if (targets.empty()) return skip_outcome("incomplete: no target box (label " + label_name({BoxRole::Kind::kTarget, 0}) + ")");
    if (rec.candidates.empty())
      return skip_outcome("incomplete: no R_0 boxes (label " + label_name({BoxRole::Kind::kCandidate, 0}) + ")");
    rec.target = targets[0];
    for (int n = 1; n <= max_round; ++n) {
      Round round;
      std::vector<int> asks;
      for (std::size_t i = 0; i < regs.size(); ++i)
        for (const auto& r : regs[i].roles) {
          if (r.round != n) continue;
          if (r.kind == BoxRole::Kind::kAsk) asks.push_back(static_cast<int>(i));
          if (r.kind == BoxRole::Kind::kCandidate) round.candidates.push_back(static_cast<int>(i));
        }
      if (asks.size() > 1)
        return fail_outcome(where, "round " + std::to_string(n) + ": " + std::to_string(asks.size()) +
                                       " questioner boxes (label " + label_name({BoxRole::Kind::kAsk, n}) + ")");
      round.question = text_of(TextRole::Kind::kQuestion, n);
      round.answer = text_of(TextRole::Kind::kAnswer, n);
      std::string missing;
      auto need = [&](bool ok, const std::string& what) {
        if (!ok) missing += (missing.empty() ? "" : ", ") + what;
      };
      need(!asks.empty(), "questioner box " + label_name({BoxRole::Kind::kAsk, n}));
      need(!round.question.empty(), "question (" + map_.text_control_for({TextRole::Kind::kQuestion, n}) + ")");
      need(!round.answer.empty(), "answer (" + map_.text_control_for({TextRole::Kind::kAnswer, n}) + ")");
      need(!round.candidates.empty(), "R_" + std::to_string(n) + " boxes " + label_name({BoxRole::Kind::kCandidate, n}));
      if (!missing.empty()) return skip_outcome("incomplete: round " + std::to_string(n) + " has no " + missing);
      round.ask = asks[0];
      rec.rounds.push_back(std::move(round));
    }
    // Identity and provenance.
    std::string rid;
    if (!map_.record_id_key.empty() && get_string(data, map_.record_id_key, rid) && !rid.empty()) {
      rec.id = several ? rid + "-" + ann.id : rid;
    } else {
      rec.id = "ls-" + task_id + (several ? "-" + std::string(ann.prediction ? "p" : "a") + ann.id : "");
    }
    std::string split;
    rec.split = opt_.split;
    if (!map_.split_key.empty() && get_string(data, map_.split_key, split)) {
      auto s = parse_split(split);
      if (!s) return fail_outcome(where + ": data." + map_.split_key, s.error().message);
      rec.split = *s;
    }
    rec.source.emplace_back("tool", std::string("labelstudio"));
    std::int64_t tid = 0;
    if (task_id_e.get(tid) == simdjson::SUCCESS) rec.source.emplace_back("task", tid);
    else rec.source.emplace_back("task", task_id);
    if (!ann.id.empty()) rec.source.emplace_back(ann.prediction ? "prediction" : "annotation", ann.id);
    if (ann.annotator) rec.source.emplace_back("annotator", *ann.annotator);
    if (auto s = check_record_references(rec); !s) return fail_outcome(where + ": " + s.error().field, s.error().message);
    Outcome o;
    o.record = std::move(rec);
    o.check = std::move(check);
    return o;
  }

  void emit(Outcome out, const ls::TaskText& t, const std::string& task, const std::string& annotation,
            const std::string& where) {
    if (out.error) {
      Error e = *out.error;
      if (e.file.empty()) e.file = file_;
      if (e.offset < 0) e.offset = static_cast<std::int64_t>(t.offset);
      rep_->errors.push_back(std::move(e));
      return;
    }
    if (!out.skip.empty()) {
      skip(task, annotation, "", out.skip);
      return;
    }
    Emitted e;
    e.id = out.record->id;
    e.line_begin = lines_->size();
    append_imdial_record(*lines_, *out.record);
    *lines_ += '\n';
    e.line_size = lines_->size() - e.line_begin;
    if (opt_.keep_records) e.record = std::move(out.record);
    e.errors_before = rep_->errors.size();
    e.offset = t.offset;
    e.where = where;
    e.check = std::move(out.check);
    emitted_->push_back(std::move(e));
  }

  const IngestOptions& opt_;
  const LabelStudioMapping& map_;
  std::string file_;
  ImageCache& images_;
  IngestReport* rep_ = nullptr;
  std::vector<Emitted>* emitted_ = nullptr;
  std::string* lines_ = nullptr;
  std::filesystem::path out_dir_;
  std::unordered_map<std::string, ResolvedImage> refs_;  // by reference (this worker's)
  std::string task_id_, ann_id_;  // for listing skipped unknown controls
  std::vector<Item> items_;
};

Result<LabelStudioMapping> load_mapping(const IngestOptions& opt) {
  if (opt.mapping_file.empty()) return default_labelstudio_mapping();
  return read_labelstudio_mapping(opt.mapping_file);
}

// Reads every task from `source`. With `sink`, opens it after the options and the mapping check
// out and streams the records into it; the caller commits or drops it.
IngestReport run(const IngestOptions& options, std::string_view file,
                 const std::function<Status(const ls::TaskChunkFn&)>& source, AtomicFile* sink = nullptr) {
  IngestReport rep;
  if (auto s = options.check(); !s) {
    rep.errors.push_back(s.error());
    return rep;
  }
  auto mapping = load_mapping(options);
  if (!mapping) {
    rep.errors.push_back(mapping.error());
    return rep;
  }
  if (sink) {
    if (auto s = sink->open(options.output); !s) {
      rep.errors.push_back(s.error());
      return rep;
    }
  }
  // Chunks of tasks (about 4 MiB) are ingested on worker threads, each with its own Ingester and
  // parser; merge() then commits them in file order.
  ImageCache images;
  const unsigned threads = options.threads == 0 ? default_parse_threads() : options.threads;
  std::vector<std::unique_ptr<Ingester>> workers;
  std::vector<ls::TaskParser> parsers(threads);
  for (unsigned i = 0; i < threads; ++i)
    workers.push_back(std::make_unique<Ingester>(options, *mapping, std::string(file), images));
  std::unordered_set<std::string> ids;
  // Line buffers go back and forth between the workers and commit(), so each is grown (and its
  // pages faulted in) once, not once per chunk.
  std::mutex spare_mu;
  std::vector<std::string> spare_lines;
  auto work = [&](ls::TaskChunk& batch, unsigned w) {
    BatchResult out;
    {
      std::lock_guard lock(spare_mu);
      if (!spare_lines.empty()) {
        out.lines = std::move(spare_lines.back());
        spare_lines.pop_back();
      }
    }
    out.lines.clear();
    out.emitted.reserve(batch.tasks.size());
    workers[w]->set_output(&out.part, &out.emitted, &out.lines);
    for (const ls::TaskText& t : batch.tasks) {
      auto root = parsers[w].parse(t, file);
      if (!root) {
        out.part.errors.push_back(root.error());
        out.stop = true;
        break;
      }
      if (!workers[w]->task(*root, t)) break;  // too many errors in this batch alone
    }
    return out;
  };
  // Commits one batch, in file order: its records' image checks, duplicate ids, the output, and
  // its counts and findings. False to stop.
  auto commit = [&](BatchResult& b) {
    auto error = b.part.errors.begin();
    auto errors_upto = [&](std::size_t n) {
      for (; error != b.part.errors.begin() + static_cast<std::ptrdiff_t>(n); ++error) rep.errors.push_back(std::move(*error));
    };
    // Lines are written in runs: the whole batch at once when nothing in it is rejected.
    std::size_t run_begin = 0, run_end = 0;
    auto write_run = [&] {
      if (sink && run_end > run_begin) sink->stream().write(b.lines.data() + run_begin, static_cast<std::streamsize>(run_end - run_begin));
      run_begin = run_end = 0;
    };
    for (Emitted& e : b.emitted) {
      errors_upto(e.errors_before);
      if (e.check) {
        const Result<Size>& decoded = e.check->image->size.get();
        std::optional<Error> bad;
        if (!decoded) {
          bad = decoded.error();
        } else if (*decoded != e.check->size) {
          const Size& d = *decoded;
          const Size& x = e.check->size;
          const bool swapped = d.width == x.height && d.height == x.width;
          bad = make_error("the export says " + std::to_string(x.width) + "x" + std::to_string(x.height) + " but '" +
                               e.check->file + "' decodes to " + std::to_string(d.width) + "x" +
                               std::to_string(d.height) +
                               (swapped ? " (width and height swapped: EXIF orientation not applied on one side)" : ""),
                           e.where + ": original_width/original_height");
        }
        if (bad) {
          if (bad->file.empty()) bad->file = std::string(file);
          if (bad->offset < 0) bad->offset = static_cast<std::int64_t>(e.offset);
          rep.errors.push_back(std::move(*bad));
          continue;
        }
      }
      if (!ids.insert(e.id).second) {
        Error d = make_error("duplicate record id '" + e.id +
                                 "' (a task id twice, e.g. one JSON_MIN record per annotation: use --annotations each)",
                             e.where);
        d.file = std::string(file);
        d.offset = static_cast<std::int64_t>(e.offset);
        rep.errors.push_back(std::move(d));
        continue;
      }
      ++rep.records;
      if (sink && rep.errors.empty()) {
        if (run_end != e.line_begin) write_run();
        if (run_end == run_begin) run_begin = e.line_begin;
        run_end = e.line_begin + e.line_size;
      }
      if (options.keep_records) rep.dataset.push_back(std::move(*e.record));
    }
    if (rep.errors.empty()) write_run();
    if (sink) sink->start_writeback();
    {
      std::lock_guard lock(spare_mu);
      spare_lines.push_back(std::move(b.lines));
    }
    errors_upto(b.part.errors.size());
    rep.tasks += b.part.tasks;
    rep.json_min = rep.json_min || b.part.json_min;
    rep.ignored_predictions += b.part.ignored_predictions;
    rep.ignored_drafts += b.part.ignored_drafts;
    std::move(b.part.skipped.begin(), b.part.skipped.end(), std::back_inserter(rep.skipped));
    for (const auto& [kind, n] : b.part.warnings) rep.warnings[kind] += n;
    for (std::string& d : b.part.warning_details)
      if (rep.warning_details.size() < 100) rep.warning_details.push_back(std::move(d));
    if (rep.errors.size() >= options.max_errors) {
      rep.errors.resize(options.max_errors);
      return false;
    }
    return !b.stop;
  };
  // Batches wait here, in order, until the images their records are checked against are decoded:
  // while the first decode loads the codecs, reading and the workers go on. What is committed,
  // and in which order, is the same as committing each batch as it comes.
  std::deque<BatchResult> pending;
  bool stopped = false;
  std::exception_ptr failure;  // from a decode (e.g. no codecs): rethrown after the pool is done
  auto decoded = [](const BatchResult& b) {
    return std::all_of(b.emitted.begin(), b.emitted.end(), [](const Emitted& e) {
      return !e.check || e.check->image->size.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
    });
  };
  auto flush = [&](bool wait) {
    while (!stopped && !pending.empty() && (wait || decoded(pending.front()))) {
      if (!commit(pending.front())) stopped = true;
      pending.pop_front();
    }
    if (stopped) pending.clear();
  };
  auto merge = [&](BatchResult&& b) {
    if (stopped) return false;
    pending.push_back(std::move(b));
    try {
      flush(false);
    } catch (...) {  // never through the pool: it would leave its threads running
      failure = std::current_exception();
      stopped = true;
    }
    return !stopped;
  };
  OrderedPool<ls::TaskChunk, BatchResult> pool(threads, work, merge);
  Status st = source([&](ls::TaskChunk& chunk) {
    pool.submit(std::move(chunk));
    chunk = pool.recycle();  // its buffer is refilled
    return !pool.stopped();
  });
  pool.finish();
  if (failure) std::rethrow_exception(failure);
  flush(true);
  if (!st) rep.errors.push_back(st.error());
  if (rep.json_min)
    rep.warnings["JSON_MIN export: region ids, relations and per-region links are not in this format"] = 1;
  return rep;
}

}  // namespace

IngestReport ingest_labelstudio_text(std::string_view text, std::string_view file_name, const IngestOptions& options) {
  IngestReport rep = run(options, file_name,
                         [&](const auto& each) { return ls::for_each_task_chunk_in_text(text, file_name, each); });
  rep.bytes = text.size();
  return rep;
}

IngestReport ingest_labelstudio(const IngestOptions& options) {
  std::uint64_t bytes = 0;
  const std::string file = options.input.string();
  AtomicFile out;
  IngestReport rep = run(
      options, file, [&](const auto& each) { return ls::for_each_task_chunk_in_file(options.input, each, &bytes); },
      options.output.empty() ? nullptr : &out);
  rep.bytes = bytes;
  if (rep.errors.empty() && !options.output.empty()) {
    if (auto s = out.commit(); !s) rep.errors.push_back(s.error());
  } else {
    out.abort();  // nothing is written when there are errors
  }
  if (!options.report_file.empty()) {
    if (auto s = write_file_atomically(options.report_file, rep.to_json() + "\n"); !s) rep.errors.push_back(s.error());
  }
  return rep;
}

LoadedDataset read_labelstudio_format(std::istream& in, std::string_view file_name, const FormatContext& context) {
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = std::move(ss).str();
  IngestOptions opt;
  opt.input = std::string(file_name);
  opt.images_dir = context.images_dir;
  opt.output = context.output_path;
  opt.split = context.split;
  IngestReport rep = ingest_labelstudio_text(text, file_name, opt);
  LoadedDataset out;
  out.errors = std::move(rep.errors);
  // Skips are not errors, but the table's reader has no report: name each one so none is silent.
  for (const auto& s : rep.skipped) {
    Error e = make_error("skipped: " + s.reason + " (use imdial ingest labelstudio for a report)",
                         "task " + s.task + (s.annotation.empty() ? "" : ": annotation " + s.annotation));
    e.file = std::string(file_name);
    out.errors.push_back(std::move(e));
  }
  out.records = std::move(rep.dataset);
  out.lines.assign(out.records.size(), 0);
  return out;
}

std::string IngestReport::summary() const {
  std::string s = "labelstudio: " + std::to_string(tasks) + " tasks, " + std::to_string(records) + " records, " +
                  std::to_string(skipped.size()) + " skipped";
  std::map<std::string, std::size_t> reasons;
  for (const auto& k : skipped) {
    std::string r = k.reason.substr(0, k.reason.find(" ("));
    if (r.starts_with("incomplete")) r = "incomplete";
    ++reasons[r];
  }
  if (!reasons.empty()) {
    s += " (";
    bool first = true;
    for (const auto& [r, n] : reasons) {
      s += (first ? "" : ", ") + std::to_string(n) + " " + r;
      first = false;
    }
    s += ")";
  }
  std::size_t w = 0;
  for (const auto& [k, n] : warnings) w += n;
  s += ", " + std::to_string(w) + " warnings";
  if (ignored_predictions) s += ", " + std::to_string(ignored_predictions) + " predictions ignored";
  if (ignored_drafts) s += ", " + std::to_string(ignored_drafts) + " drafts ignored";
  if (!errors.empty()) s += ", " + std::to_string(errors.size()) + " errors";
  return s;
}

std::string IngestReport::to_json() const {
  JsonWriter w;
  w.begin_object();
  w.key("tasks").value(static_cast<std::int64_t>(tasks));
  w.key("records").value(static_cast<std::int64_t>(records));
  w.key("json_min").value(json_min);
  w.key("skipped").begin_array();
  for (const auto& s : skipped) {
    w.begin_object().key("task").value(s.task);
    if (!s.annotation.empty()) w.key("annotation").value(s.annotation);
    if (!s.region.empty()) w.key("region").value(s.region);
    w.key("reason").value(s.reason).end_object();
  }
  w.end_array();
  w.key("warnings").begin_object();
  for (const auto& [k, n] : warnings) w.key(k).value(static_cast<std::int64_t>(n));
  w.end_object();
  w.key("warning_details").begin_array();
  for (const auto& d : warning_details) w.value(d);
  w.end_array();
  w.key("ignored").begin_object();
  w.key("predictions").value(static_cast<std::int64_t>(ignored_predictions));
  w.key("drafts").value(static_cast<std::int64_t>(ignored_drafts));
  w.end_object();
  w.key("errors").begin_array();
  for (const auto& e : errors) w.value(e.str());
  w.end_array();
  w.end_object();
  return w.take();
}

}  // namespace imdial::converters
