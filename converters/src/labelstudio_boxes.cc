// The generic layer: every rectangle of any Label Studio image project in pixels, read through
// the ingest's reader (labelstudio_reader.h) and converted as the ingest converts (percent ->
// pixels, labelstudio_assemble.h). Chunks of tasks are read on worker threads and listed in file
// order.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "imdial/formats/image.h"
#include "imdial/formats/json.h"
#include "imdial/formats/text.h"
#include "imdial/formats/ordered_pool.h"
#include "labelstudio_assemble.h"
#include "labelstudio_images.h"
#include "labelstudio_reader.h"

namespace imdial::converters {
namespace {

using simdjson::dom::element;

// What a worker made of one chunk, up to the first error.
struct BoxesBatch {
  std::vector<LabelStudioRect> rects;
  std::string lines;       // the rectangles formatted, when the caller takes lines
  std::size_t listed = 0;  // rectangles
  std::size_t tasks = 0;
  std::size_t no_size = 0;
  std::size_t polygons = 0;  // listed as their enclosing boxes
  std::map<std::string, std::size_t> other_regions;
  std::optional<Error> error;  // the listing stops here
  std::vector<Error> rejected;  // regions with impossible values: not listed, the listing goes on
};

// Impossible values of one rectangle: a size that is no image, a corner beyond the image (in
// percent, with the ingest's tolerance). The message names the field; nullopt when it is usable.
std::optional<Error> impossible(const ls::Item& it, Size size) {
  if (size.width <= 0 || size.height <= 0)
    return make_error(std::to_string(size.width) + "x" + std::to_string(size.height) + " is not an image size",
                      "original_width/original_height");
  constexpr double kEps = 0.01;
  auto in = [](double v) { return std::isfinite(v) && v >= -kEps && v <= 100 + kEps; };
  auto bad = [](const char* field, double v) {
    std::string n;
    append_json_number(n, v);
    return make_error(n + " outside [0, 100] percent", field);
  };
  if (!in(it.x)) return bad("x", it.x);
  if (!in(it.y)) return bad("y", it.y);
  if (!(std::isfinite(it.w) && std::abs(it.w) <= 100 + kEps)) return bad("width", it.w);
  if (!(std::isfinite(it.h) && std::abs(it.h) <= 100 + kEps)) return bad("height", it.h);
  if (it.rotation == 0 && !in(it.x + it.w)) return bad("x + width", it.x + it.w);
  if (it.rotation == 0 && !in(it.y + it.h)) return bad("y + height", it.y + it.h);
  return std::nullopt;
}

// The image a rectangle is drawn on, as the task's data refers to it: data[to_name] (the name
// of the Image object, which is the data key in most configs), else data.image.
std::string image_reference(const ls::ExportTask& task, std::string_view to_name) {
  if (!task.json_min && !task.data_is_object) return {};
  std::string_view s;
  if (!to_name.empty() && task.data.at_key(to_name).get(s) == simdjson::SUCCESS) return std::string(s);
  if (task.data.at_key("image").get(s) == simdjson::SUCCESS) return std::string(s);
  return {};
}

// One per worker thread.
class RectangleLister {
 public:
  RectangleLister(const BoxesOptions& options, std::string file, ls::ImageFactsCache& images)
      : opt_(options), file_(file), images_(images), reader_(std::move(file)) {}

  // False on an error (in out.error).
  bool task(element root, const ls::TaskText& text, BoxesBatch& out) {
    ++out.tasks;
    offset_ = static_cast<std::int64_t>(text.offset);
    ls::ExportTask task;
    if (auto s = reader_.task(root, text, task); !s) {
      out.error = s.error();
      return false;
    }
    const std::string id = task.id.value_or("#" + std::to_string(text.index));
    const std::string where = "task " + id;
    if (task.json_min) {
      const ls::ExportAnnotation ann = reader_.json_min_annotation(task);
      return annotation(task, ann, id, where + (ann.meta.id.empty() ? "" : ": annotation " + ann.meta.id), out);
    }
    ls::ExportAnnotations anns;
    reader_.annotations(task, where, opt_.include_predictions, anns);
    for (const ls::ExportAnnotation& a : anns.list) {
      if (a.was_cancelled && !opt_.include_cancelled) continue;  // as the ingest skips them
      const std::string awhere = where + ": " + (a.meta.prediction ? "prediction " : "annotation ") + a.meta.id;
      if (!annotation(task, a, id, awhere, out)) return false;
    }
    if (anns.error) {
      out.error = std::move(anns.error);
      return false;
    }
    return true;
  }

 private:
  // One annotation's rectangles: the items of one region id are one rectangle (labels merged; the
  // geometry of its first item that has one with the image size).
  bool annotation(const ls::ExportTask& task, const ls::ExportAnnotation& ann, const std::string& id,
                  const std::string& where, BoxesBatch& out) {
    items_.clear();
    ls::ReadFindings found;
    const bool ok = reader_.rectangles(task, ann, where, items_, found, opt_.polygons_as_boxes);
    for (const auto& [type, n] : found.other_regions) out.other_regions[type] += n;
    if (!ok) {
      out.error = std::move(found.errors.back());
      return false;
    }
    struct Pending {
      LabelStudioRect rect;
      bool has_geometry = false;
      bool no_size = false;
      bool rejected = false;
    };
    std::vector<Pending> regions;
    for (const ls::Item& it : items_) {
      auto p = it.anonymous ? regions.end() : std::find_if(regions.begin(), regions.end(), [&](const Pending& r) {
        return r.rect.region == it.region;
      });
      if (p == regions.end()) {
        p = regions.emplace(regions.end());
        p->rect.task = id;
        p->rect.annotation = ann.meta.id;
        p->rect.prediction = ann.meta.prediction;
        if (!it.anonymous) p->rect.region = it.region;
        p->rect.from_name = std::string(it.from_name);
        p->rect.image_ref = image_reference(task, it.to_name);
        p->rect.polygon = it.polygon;
      }
      std::vector<std::string>& labels = p->rect.labels;
      for (const auto& l : it.labels)  // JSON_MIN lists a box's labels as they are
        if (task.json_min || std::find(labels.begin(), labels.end(), l) == labels.end()) labels.push_back(l);
      if (p->has_geometry || !it.has_geometry) continue;
      auto reject = [&](Error e) {
        e.field = where + ": region " + (it.anonymous ? "#" + std::to_string(it.index) : it.region) +
                  (e.field.empty() ? "" : ": " + e.field);
        out.rejected.push_back(at_offset(std::move(e), file_, offset_));
        p->rejected = true;
      };
      // The size: the result's, else the image's under --images, else --size.
      std::optional<Size> size = it.size;
      if (!size && !opt_.images_dir.empty()) {
        auto s = size_of_image(p->rect.image_ref);
        if (s) size = *s;
        else if (!opt_.size) {
          reject(s.error());
          continue;
        }
      }
      if (!size) size = opt_.size;
      if (!size) {  // no pixel size (results created through the API): counted, not printed
        p->no_size = true;
        continue;
      }
      if (auto e = impossible(it, *size)) {
        reject(std::move(*e));
        continue;
      }
      const ls::PixelRect px = ls::percent_to_pixels(it.x, it.y, it.w, it.h, it.rotation, *size);
      p->rect.image = *size;
      p->rect.x = px.x;
      p->rect.y = px.y;
      p->rect.width = px.w;
      p->rect.height = px.h;
      p->rect.rotation = it.rotation;
      p->rect.box = px.box;
      p->has_geometry = true;
    }
    for (Pending& p : regions) {
      if (!p.has_geometry) {
        if (p.no_size && !p.rejected) ++out.no_size;
        continue;
      }
      if (p.rect.polygon) ++out.polygons;
      out.rects.push_back(std::move(p.rect));
    }
    return true;
  }

  // The decoded size of the image `reference` stands for under --images: found as ingest finds
  // it, and read and decoded once per run through the cache the workers share.
  Result<Size> size_of_image(const std::string& reference) {
    if (reference.empty())
      return make_error("no image reference in the task's data (data.<to_name> or data.image) to look up under --images");
    auto found = image_paths_.find(reference);
    if (found == image_paths_.end()) {
      std::optional<std::filesystem::path> path;
      const auto candidates = ls::image_candidates(reference, opt_.images_dir);
      std::string tried;
      for (const auto& c : candidates) {
        std::error_code ec;
        if (std::filesystem::is_regular_file(c, ec)) {
          path = c;
          break;
        }
        tried += (tried.empty() ? "" : ", ") + c.string();
      }
      Result<std::filesystem::path> where = make_error("image '" + reference + "' not found under --images (tried " + tried + ")");
      if (path) where = *path;
      found = image_paths_.emplace(reference, std::move(where)).first;
    }
    if (!found->second) return found->second.error();
    auto image = images_.get(*found->second);
    if (!image) return image.error();
    return (*image)->size.get();
  }

  const BoxesOptions& opt_;
  std::string file_;
  ls::ImageFactsCache& images_;
  std::unordered_map<std::string, Result<std::filesystem::path>> image_paths_;  // by reference
  std::int64_t offset_ = 0;  // of the task being listed
  ls::LabelStudioReader reader_;
  std::vector<ls::Item> items_;
};

// The rectangles go to `each` one by one, or formatted to `lines` (on the workers).
struct BoxesSink {
  const std::function<void(const LabelStudioRect&)>* each = nullptr;
  const std::function<void(std::string_view)>* lines = nullptr;
};

BoxesReport run_boxes(const std::function<Status(const ls::TaskChunkFn&)>& source, std::string_view file,
                      const BoxesOptions& options, BoxesSink sink) {
  BoxesReport report;
  const unsigned threads = options.threads == 0 ? default_parse_threads() : options.threads;
  std::vector<ls::TaskParser> parsers(threads);
  ls::ImageFactsCache images;  // under --images: each file read and decoded once, for every worker
  std::vector<std::unique_ptr<RectangleLister>> listers;
  for (unsigned i = 0; i < threads; ++i)
    listers.push_back(std::make_unique<RectangleLister>(options, std::string(file), images));
  // Line buffers go back and forth between the workers and merge(), so each is grown (and its
  // pages faulted in) once, not once per chunk.
  std::mutex spare_mu;
  std::vector<std::string> spare_lines;
  auto work = [&](ls::TaskChunk& chunk, unsigned w) {
    BoxesBatch out;
    if (sink.lines) {
      std::lock_guard lock(spare_mu);
      if (!spare_lines.empty()) {
        out.lines = std::move(spare_lines.back());
        spare_lines.pop_back();
      }
      out.lines.clear();
    }
    for (const ls::TaskText& t : chunk.tasks) {
      auto root = parsers[w].parse(t, file);
      if (!root) {
        out.error = root.error();
        break;
      }
      const bool ok = listers[w]->task(*root, t, out);
      if (sink.lines) {  // formatted here, on the worker
        out.listed += out.rects.size();
        for (const LabelStudioRect& r : out.rects) out.lines.append(format_labelstudio_rect(r)).push_back('\n');
        out.rects.clear();
      }
      if (!ok) break;
    }
    if (sink.each) out.listed = out.rects.size();
    return out;
  };
  bool stopped = false;
  auto merge = [&](BoxesBatch&& b) {
    if (sink.lines) {
      if (!b.lines.empty()) (*sink.lines)(b.lines);
      std::lock_guard lock(spare_mu);
      spare_lines.push_back(std::move(b.lines));
    }
    if (sink.each)
      for (const LabelStudioRect& r : b.rects) (*sink.each)(r);
    report.rects += b.listed;
    report.tasks += b.tasks;
    report.without_size += b.no_size;
    report.polygons += b.polygons;
    for (const auto& [type, n] : b.other_regions) report.other_regions[type] += n;
    std::move(b.rejected.begin(), b.rejected.end(), std::back_inserter(report.errors));
    if (b.error) {
      report.errors.push_back(std::move(*b.error));
      stopped = true;
    }
    return !stopped;
  };
  OrderedPool<ls::TaskChunk, BoxesBatch> pool(threads, work, merge);
  Status st = source([&](ls::TaskChunk& chunk) {
    pool.submit(std::move(chunk));
    chunk = pool.recycle();
    return !pool.stopped();
  });
  pool.finish();
  if (!st && !stopped) report.errors.push_back(st.error());  // not reached after the first error
  // An export without a task lists nothing: an error, not an empty listing.
  if (report.tasks == 0 && report.errors.empty()) report.errors.push_back(file_error(std::string(file), "no tasks"));
  // Tasks without one rectangle to list (every annotation cancelled or empty) list nothing either.
  if (report.tasks > 0 && report.rects == 0 && report.without_size == 0 && report.other_regions.empty() && report.errors.empty())
    report.errors.push_back(file_error(std::string(file), "no rectangles in its " + plural(report.tasks, "task") +
                                                           (options.include_predictions ? "" : " (predictions are listed with --predictions)")));
  return report;
}

}  // namespace

Status BoxesOptions::check() const {
  if (input.empty()) return make_error("no export file", "EXPORT");
  return {};
}

namespace {

BoxesReport boxes_of_file(const BoxesOptions& options, BoxesSink sink) {
  if (auto s = options.check(); !s) {
    BoxesReport r;
    r.errors.push_back(s.error());
    return r;
  }
  const std::string file = options.input.string();
  return run_boxes([&](const auto& each) { return ls::for_each_task_chunk_in_file(options.input, each); }, file,
                   options, sink);
}

}  // namespace

BoxesReport labelstudio_boxes(const BoxesOptions& options, const std::function<void(const LabelStudioRect&)>& fn) {
  return boxes_of_file(options, {&fn, nullptr});
}

BoxesReport labelstudio_boxes_lines(const BoxesOptions& options, const std::function<void(std::string_view)>& write) {
  return boxes_of_file(options, {nullptr, &write});
}

BoxesReport labelstudio_boxes_text(std::string_view text, std::string_view file_name, const BoxesOptions& options,
                                   const std::function<void(const LabelStudioRect&)>& fn) {
  return run_boxes([&](const auto& each) { return ls::for_each_task_chunk_in_text(text, file_name, each); }, file_name,
                   options, {&fn, nullptr});
}

std::string format_labelstudio_rect(const LabelStudioRect& r) {
  JsonWriter w;
  w.begin_object();
  w.key("task").value(r.task);
  w.key("annotation").value(r.annotation);
  if (r.prediction) w.key("prediction").value(true);
  w.key("region").value(r.region);
  w.key("from_name").value(r.from_name);
  if (r.polygon) w.key("polygon").value(true);
  w.key("labels").begin_array();
  for (const auto& l : r.labels) w.value(l);
  w.end_array();
  w.key("box").value(r.box);
  w.key("rotation").value(r.rotation);
  w.key("rect").begin_array().value(r.x).value(r.y).value(r.width).value(r.height).end_array();
  w.key("image").begin_array().value(r.image.width).value(r.image.height).end_array();
  w.key("image_ref").value(r.image_ref);
  w.end_object();
  return w.take();
}

}  // namespace imdial::converters
