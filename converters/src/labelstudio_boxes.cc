// The generic layer: rectangles of any Label Studio image project in pixels, plus the helpers
// the ingester shares with it (percent -> pixels, image references).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "imdial/formats/json.h"
#include "labelstudio_internal.h"

namespace imdial::converters {
namespace ls {

PixelRect percent_to_pixels(double x, double y, double w, double h, double rotation, Size size) {
  const double W = size.width, H = size.height;
  PixelRect r;
  if (rotation == 0) {
    // Both corners straight from the percent values; a negative size is normalised.
    double x1 = x * W / 100, x2 = (x + w) * W / 100, y1 = y * H / 100, y2 = (y + h) * H / 100;
    if (x2 < x1) std::swap(x1, x2);
    if (y2 < y1) std::swap(y1, y2);
    r.box = {x1, y1, x2, y2};
    r.x = x1;
    r.y = y1;
    r.w = x2 - x1;
    r.h = y2 - y1;
    return r;
  }
  r.x = x * W / 100;
  r.y = y * H / 100;
  r.w = w * W / 100;
  r.h = h * H / 100;
  r.box = enclose_rotated(r.x, r.y, r.w, r.h, rotation);
  // Normalise a negative size by moving the corner along the rotated axes (same rectangle).
  const double t = rotation * std::numbers::pi / 180.0;
  if (r.w < 0) {
    r.x += r.w * std::cos(t);
    r.y += r.w * std::sin(t);
    r.w = -r.w;
  }
  if (r.h < 0) {
    r.x -= r.h * std::sin(t);
    r.y += r.h * std::cos(t);
    r.h = -r.h;
  }
  return r;
}

std::string url_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%' && i + 2 < text.size() && hex(text[i + 1]) >= 0 && hex(text[i + 2]) >= 0) {
      out += static_cast<char>(hex(text[i + 1]) * 16 + hex(text[i + 2]));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

namespace {

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

std::string basename_of(std::string_view path) {
  auto slash = path.find_last_of('/');
  return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

// "1f2e3d4c-scene.png" -> "scene.png" (Label Studio's upload prefix, LS PR #1426).
std::string strip_upload_prefix(const std::string& name) {
  if (name.size() > 9 && name[8] == '-' &&
      std::all_of(name.begin(), name.begin() + 8, [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); }))
    return name.substr(9);
  return name;
}

struct Parsed {
  enum class Kind { kUpload, kLocalFiles, kBucket, kHttp, kPlain } kind = Kind::kPlain;
  std::string project;  // upload project id, or bucket
  std::string path;     // upload name, local path, bucket key, URL path, or the plain reference
};

Parsed parse_reference(std::string_view ref) {
  Parsed p;
  if (starts_with(ref, "/data/upload/")) {
    std::string_view rest = ref.substr(13);
    auto slash = rest.find('/');
    p.kind = Parsed::Kind::kUpload;
    if (slash != std::string_view::npos) {
      p.project = std::string(rest.substr(0, slash));
      rest = rest.substr(slash + 1);
    }
    p.path = url_decode(rest);
    return p;
  }
  if (auto d = ref.find("/data/local-files/"); d != std::string_view::npos) {
    auto q = ref.find("d=", d);
    if (q != std::string_view::npos) {
      std::string_view v = ref.substr(q + 2);
      if (auto amp = v.find('&'); amp != std::string_view::npos) v = v.substr(0, amp);
      p.kind = Parsed::Kind::kLocalFiles;
      p.path = url_decode(v);
      while (!p.path.empty() && p.path[0] == '/') p.path.erase(0, 1);
      return p;
    }
  }
  for (std::string_view scheme : {"s3://", "gs://", "azure-blob://", "gcs://"}) {
    if (starts_with(ref, scheme)) {
      std::string_view rest = ref.substr(scheme.size());
      auto slash = rest.find('/');
      p.kind = Parsed::Kind::kBucket;
      p.project = std::string(rest.substr(0, slash));
      p.path = slash == std::string_view::npos ? std::string() : url_decode(rest.substr(slash + 1));
      return p;
    }
  }
  for (std::string_view scheme : {"http://", "https://"}) {
    if (starts_with(ref, scheme)) {
      std::string_view rest = ref.substr(scheme.size());
      auto slash = rest.find('/');
      rest = slash == std::string_view::npos ? std::string_view() : rest.substr(slash + 1);
      if (auto q = rest.find_first_of("?#"); q != std::string_view::npos) rest = rest.substr(0, q);
      p.kind = Parsed::Kind::kHttp;
      p.path = url_decode(rest);
      return p;
    }
  }
  p.path = std::string(ref);
  return p;
}

}  // namespace

std::string image_local_name(std::string_view reference) {
  Parsed p = parse_reference(reference);
  if (p.kind == Parsed::Kind::kUpload) return strip_upload_prefix(basename_of(p.path));
  return p.path;
}

std::vector<std::filesystem::path> image_candidates(std::string_view reference, const std::filesystem::path& dir) {
  Parsed p = parse_reference(reference);
  std::vector<std::string> rel;
  const std::string base = basename_of(p.path);
  switch (p.kind) {
    case Parsed::Kind::kUpload:
      if (!p.project.empty()) rel.push_back(p.project + "/" + p.path);
      rel.push_back(p.path);
      rel.push_back(strip_upload_prefix(base));
      break;
    case Parsed::Kind::kLocalFiles:
    case Parsed::Kind::kHttp:
      rel.push_back(p.path);
      rel.push_back(base);
      break;
    case Parsed::Kind::kBucket:
      rel.push_back(p.project + "/" + p.path);
      rel.push_back(p.path);
      rel.push_back(base);
      break;
    case Parsed::Kind::kPlain:
      if (std::filesystem::path(p.path).is_absolute()) return {std::filesystem::path(p.path)};
      rel.push_back(p.path);
      rel.push_back(base);
      break;
  }
  std::vector<std::filesystem::path> out;
  for (const std::string& r : rel) {
    if (r.empty()) continue;
    std::filesystem::path rp(r);
    // A reference never leaves the images folder.
    if (std::any_of(rp.begin(), rp.end(), [](const std::filesystem::path& c) { return c == ".."; })) continue;
    std::filesystem::path full = dir / rp;
    if (std::find(out.begin(), out.end(), full) == out.end()) out.push_back(full);
  }
  return out;
}

}  // namespace ls

namespace {

using simdjson::dom::element;

bool is_rect_type(std::string_view t) { return t == "rectanglelabels" || t == "rectangle"; }
bool is_region_type(std::string_view t) {
  return t.ends_with("labels") || t == "polygon" || t == "keypoint" || t == "ellipse" || t == "brush" ||
         t == "rectangle";
}

struct Collect {
  const BoxesOptions& opt;
  std::string_view file;
  BoxesReport& report;
  const std::function<void(const LabelStudioRect&)>& fn;

  Status rect_from(simdjson::dom::object value, Size size, const std::string& path, LabelStudioRect& out) {
    FieldReader r;
    JsonObject v(r, value, path, true);
    const double x = v.number("x"), y = v.number("y"), w = v.number("width"), h = v.number("height");
    const double rot = v.opt_number("rotation").value_or(0);
    if (r.failed()) return r.error();
    ls::PixelRect px = ls::percent_to_pixels(x, y, w, h, rot, size);
    out.image = size;
    out.x = px.x;
    out.y = px.y;
    out.width = px.w;
    out.height = px.h;
    out.rotation = rot;
    out.box = px.box;
    return {};
  }

  Size size_of(JsonObject& item, FieldReader& r) {
    auto w = item.opt_integer("original_width"), h = item.opt_integer("original_height");
    if (r.failed()) return {};
    if (!w || !h) {
      r.fail(item.path_of(w ? "original_height" : "original_width"), "missing (the pixel size of the image)");
      return {};
    }
    return {static_cast<int>(*w), static_cast<int>(*h)};
  }

  // One annotation's (or prediction's) result list.
  Status results(simdjson::dom::array list, const std::string& task, const std::string& annotation, bool prediction,
                 const std::string& path) {
    struct Pending {
      LabelStudioRect rect;
      bool has_geometry = false;
      bool no_size = false;
    };
    std::vector<Pending> regions;
    std::size_t i = 0;
    for (element e : list) {
      const std::string ipath = index_path(path, i++);
      FieldReader r;
      JsonObject item = r.object(e, ipath);
      std::string type = item.opt_string("type").value_or("");
      if (r.failed()) return r.error();
      if (!is_rect_type(type) && type != "labels") {
        if (is_region_type(type)) ++report.other_regions[type];
        continue;
      }
      std::string id = item.opt_string("id").value_or("");
      auto it = id.empty() ? regions.end()
                           : std::find_if(regions.begin(), regions.end(), [&](const Pending& p) { return p.rect.region == id; });
      if (it == regions.end()) {
        regions.emplace_back();
        it = regions.end() - 1;
        it->rect.task = task;
        it->rect.annotation = annotation;
        it->rect.prediction = prediction;
        it->rect.region = id;
        it->rect.from_name = item.opt_string("from_name").value_or("");
      }
      JsonObject value = item.object("value");
      if (r.failed()) return r.error();
      for (std::string_view key : {"rectanglelabels", "labels"}) {
        if (auto l = value.get(key)) {
          auto labels = r.array(*l, value.path_of(key)).strings();
          if (r.failed()) return r.error();
          for (auto& s : labels)
            if (std::find(it->rect.labels.begin(), it->rect.labels.end(), s) == it->rect.labels.end())
              it->rect.labels.push_back(s);
        }
      }
      if (!it->has_geometry && (is_rect_type(type) || value.has("x"))) {
        if (!item.has("original_width") && !item.has("original_height")) {
          // No pixel size (results created through the API): counted, not printed.
          it->no_size = true;
          continue;
        }
        Size size = size_of(item, r);
        if (r.failed()) return r.error();
        if (auto s = rect_from(value.raw(), size, value.path(), it->rect); !s) return s;
        it->has_geometry = true;
      }
    }
    for (const Pending& p : regions) {
      if (!p.has_geometry) {
        if (p.no_size) ++report.other_regions["rectangle without original_width/height"];
        continue;
      }
      ++report.rects;
      fn(p.rect);
    }
    return {};
  }

  Status json_min(JsonObject& task, const std::string& id, const std::string& path) {
    std::string annotation;
    if (auto a = task.get("annotation_id")) annotation = ls::id_text(*a).value_or("");
    for (auto field : task.raw()) {
      simdjson::dom::array list;
      if (field.value.get(list) != simdjson::SUCCESS) continue;
      std::size_t i = 0;
      for (element e : list) {
        const std::string ipath = index_path(task.path_of(field.key), i++);
        simdjson::dom::object o;
        if (e.get(o) != simdjson::SUCCESS) break;
        element labels;
        if (o.at_key("rectanglelabels").get(labels) != simdjson::SUCCESS) continue;
        FieldReader r;
        JsonObject item(r, o, ipath, true);
        LabelStudioRect rect;
        rect.task = id;
        rect.annotation = annotation;
        rect.from_name = std::string(field.key);
        rect.labels = r.array(labels, item.path_of("rectanglelabels")).strings();
        Size size = size_of(item, r);
        if (r.failed()) return r.error();
        if (auto s = rect_from(o, size, ipath, rect); !s) return s;
        ++report.rects;
        fn(rect);
      }
    }
    (void)path;
    return {};
  }

  Status task(element root, const ls::TaskText& t) {
    FieldReader r;
    JsonObject task = r.object(root, "");
    std::string id = "#" + std::to_string(t.index);
    if (auto e = task.get("id")) {
      if (auto s = ls::id_text(*e)) id = *s;
    }
    if (r.failed()) return r.error();
    const std::string path = "task " + id;
    auto annotations = task.get("annotations");
    if (!annotations) annotations = task.get("completions");
    if (!annotations) return json_min(task, id, path);
    auto each = [&](element list_e, std::string_view what, bool prediction) -> Status {
      JsonArray list = r.array(list_e, path + ": " + std::string(what));
      if (r.failed()) return r.error();
      std::size_t k = 0;
      for (element a : list.raw()) {
        const std::string apath = index_path(list.path(), k++);
        if (prediction && a.is_number()) continue;  // snapshot exports list prediction ids only
        JsonObject ann = r.object(a, apath);
        std::string aid = "#" + std::to_string(k - 1);
        if (auto ide = ann.get("id")) aid = ls::id_text(*ide).value_or(aid);
        JsonArray res = ann.array("result");
        if (r.failed()) return r.error();
        if (auto s = results(res.raw(), id, aid, prediction, apath + ".result"); !s) return s;
      }
      return {};
    };
    if (auto s = each(*annotations, "annotations", false); !s) return s;
    if (opt.include_predictions) {
      if (auto p = task.get("predictions"))
        if (auto s = each(*p, "predictions", true); !s) return s;
    }
    return {};
  }
};

BoxesReport run_boxes(const std::function<Status(const ls::TaskFn&)>& source,
                      std::string_view file, const BoxesOptions& options,
                      const std::function<void(const LabelStudioRect&)>& fn) {
  BoxesReport report;
  Collect c{options, file, report, fn};
  ls::TaskParser parser;
  Status st = source([&](const ls::TaskText& t) {
    auto root = parser.parse(t, file);
    if (!root) {
      report.errors.push_back(root.error());
      return false;
    }
    ++report.tasks;
    if (auto s = c.task(*root, t); !s) {
      Error e = s.error();
      e.file = std::string(file);
      e.offset = static_cast<std::int64_t>(t.offset);
      report.errors.push_back(std::move(e));
      return false;
    }
    return true;
  });
  if (!st) report.errors.push_back(st.error());
  return report;
}

}  // namespace

Status BoxesOptions::check() const {
  if (input.empty()) return make_error("no export file", "EXPORT");
  return {};
}

BoxesReport labelstudio_boxes(const BoxesOptions& options, const std::function<void(const LabelStudioRect&)>& fn) {
  if (auto s = options.check(); !s) {
    BoxesReport r;
    r.errors.push_back(s.error());
    return r;
  }
  const std::string file = options.input.string();
  return run_boxes([&](const auto& each) { return ls::for_each_task_in_file(options.input, each); }, file, options, fn);
}

BoxesReport labelstudio_boxes_text(std::string_view text, std::string_view file_name, const BoxesOptions& options,
                                   const std::function<void(const LabelStudioRect&)>& fn) {
  return run_boxes([&](const auto& each) { return ls::for_each_task_in_text(text, file_name, each); }, file_name,
                   options, fn);
}

std::string format_labelstudio_rect(const LabelStudioRect& r) {
  JsonWriter w;
  w.begin_object();
  w.key("task").value(r.task);
  w.key("annotation").value(r.annotation);
  if (r.prediction) w.key("prediction").value(true);
  w.key("region").value(r.region);
  w.key("from_name").value(r.from_name);
  w.key("labels").begin_array();
  for (const auto& l : r.labels) w.value(l);
  w.end_array();
  w.key("box").begin_array().value(r.box.x1).value(r.box.y1).value(r.box.x2).value(r.box.y2).end_array();
  w.key("rotation").value(r.rotation);
  w.key("rect").begin_array().value(r.x).value(r.y).value(r.width).value(r.height).end_array();
  w.key("image").begin_array().value(r.image.width).value(r.image.height).end_array();
  w.end_object();
  return w.take();
}

}  // namespace imdial::converters
