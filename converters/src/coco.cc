// COCO detection files (converters/COCO.md): IM-Dial -> COCO with the dialogues kept in each
// image's "imdial" member, COCO -> IM-Dial back, and a COCO file's boxes added to the regions of a
// dataset's records (--from coco --dataset D).
#include "imdial/converters/coco.h"

#include <algorithm>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/text.h"
#include "imdial/formats/quantize.h"

namespace imdial::converters {
namespace {

std::string image_identity(const Record& r, const std::filesystem::path& input) {
  if (!r.image.sha256.empty()) return "sha256:" + r.image.sha256;
  return "file:" + real_path(resolve_relative(std::filesystem::absolute(input.empty() ? "x" : input), r.image.file)).string();
}

using BoxKey = std::tuple<double, double, double, double, std::string>;

}  // namespace

Status write_coco(std::ostream& out, const std::vector<Record>& records, const FormatContext& ctx, ConvertStats& stats) {
  struct Image {
    const Record* first = nullptr;
    std::vector<std::pair<const Record*, std::int64_t>> records;  // with its position in the file
    std::map<BoxKey, std::int64_t> annotation_of;  // region -> annotation id
  };
  std::vector<Image> images;
  std::map<std::string, std::size_t> image_index;
  std::set<std::string> names;
  bool any_uncategorised = false;
  std::size_t with_bins = 0;
  for (const Record& r : records) {
    auto [it, added] = image_index.emplace(image_identity(r, ctx.input_path), images.size());
    if (added) images.push_back({&r, {}, {}});
    images[it->second].records.emplace_back(&r, static_cast<std::int64_t>(&r - records.data()));
    for (const Region& g : r.regions) {
      if (g.category.empty()) any_uncategorised = true;
      else names.insert(g.category);
    }
    if (r.quant) ++with_bins;
  }
  std::map<std::string, std::int64_t> category_id;
  std::int64_t next = 1;
  for (const std::string& n : names) category_id[n] = next++;
  if (with_bins)
    stats.warnings.push_back(std::to_string(with_bins) + " records' quantised view (bins) is not kept: `imdial quantize` adds it again");

  JsonWriter w;
  w.begin_object();
  w.key("info").begin_object().key("description").value("IM-Dial v1 dataset (imdial convert --to coco; converters/COCO.md)");
  w.key("version").value("1").end_object();
  w.key("licenses").begin_array().end_array();
  w.key("categories").begin_array();
  if (any_uncategorised)
    w.begin_object().key("id").value(0).key("name").value(kNoCategory).key("supercategory").value("object")
        .key("imdial").begin_object().key("no_category").value(true).end_object().end_object();
  for (const auto& [name, id] : category_id)
    w.begin_object().key("id").value(id).key("name").value(name).key("supercategory").value("object").end_object();
  w.end_array();

  // Annotations: one per distinct (box, category) of an image, over all its dialogues.
  std::string annotations;
  JsonWriter a(std::move(annotations), JsonWriter::Style::kCompact);
  a.begin_array();
  std::int64_t next_annotation = 1;
  w.key("images").begin_array();
  simdjson::dom::parser parser;
  for (std::size_t i = 0; i < images.size(); ++i) {
    Image& im = images[i];
    const std::int64_t image_id = static_cast<std::int64_t>(i) + 1;
    w.begin_object().key("id").value(image_id);
    w.key("file_name").value(rebase_path(ctx.input_path, ctx.output_path, im.first->image.file));
    w.key("width").value(im.first->image.width).key("height").value(im.first->image.height);
    w.key("imdial").begin_object();
    if (!im.first->image.sha256.empty()) w.key("sha256").value(im.first->image.sha256);
    w.key("dialogues").begin_array();
    for (const auto& [r, position] : im.records) {
      Record copy = *r;
      if (copy.cloud) copy.cloud->file = rebase_path(ctx.input_path, ctx.output_path, copy.cloud->file);
      // The record's own line, minus what COCO holds (image, regions) and the bins.
      const std::string line = format_imdial_record(copy);
      simdjson::dom::object o;
      if (parser.parse(line).get(o) != simdjson::SUCCESS) return make_error("internal: cannot re-read record '" + r->id + "'");
      w.begin_object().key("order").value(position);  // COCO groups by image: the file's order comes back from this
      for (auto field : o) {
        if (field.key == "imdial" || field.key == "image" || field.key == "regions" || field.key == "quant") continue;
        w.key(field.key).raw(simdjson::minify(field.value));
      }
      w.key("annotations").begin_array();
      for (const Region& g : r->regions) {
        const BoxKey key{g.box.x1, g.box.y1, g.box.x2, g.box.y2, g.category};
        auto [it, added] = im.annotation_of.emplace(key, next_annotation);
        if (added) {
          ++next_annotation;
          a.begin_object().key("id").value(it->second).key("image_id").value(image_id);
          a.key("category_id").value(g.category.empty() ? std::int64_t{0} : category_id[g.category]);
          a.key("bbox").begin_array().value(g.box.x1).value(g.box.y1).value(g.box.width()).value(g.box.height()).end_array();
          a.key("area").value(g.box.width() * g.box.height()).key("iscrowd").value(0);
          // The corners as IM-Dial has them: x1 + (x2 - x1) need not give x2 back in floating point.
          a.key("imdial").begin_object().key("box").value(g.box).end_object();
          a.end_object();
        }
        w.value(it->second);
      }
      w.end_array().end_object();
    }
    w.end_array().end_object().end_object();
  }
  w.end_array();
  a.end_array();
  w.key("annotations").raw(a.str());
  w.end_object();
  out << w.str() << '\n';
  return {};
}

namespace {

struct Annotation {
  std::int64_t image_id = 0;
  Box box;
  std::string category;
  std::string path;  // annotations[i], for messages
};

struct CocoFile {
  struct Image {
    std::int64_t id = 0;
    std::string file_name;
    int width = 0, height = 0;
    std::string sha256;
    std::optional<simdjson::dom::array> dialogues;
    std::string path;  // for messages: images[i]
  };
  std::vector<Image> images;
  std::map<std::int64_t, Annotation> annotations;
  std::map<std::int64_t, std::vector<std::int64_t>> of_image;  // image id -> annotation ids, in file order
};

// The images, annotations and categories of a COCO detection file (other members are kept out).
Status read_coco_file(simdjson::dom::element root, CocoFile& out) {
  FieldReader r;
  if (root.type() == simdjson::dom::element_type::ARRAY)
    return make_error("a COCO results list (a JSON array) names images only by id: give the COCO file with its "
                      "\"images\" and \"annotations\"");
  JsonObject o = r.object(root, "");
  std::map<std::int64_t, std::string> categories;
  std::set<std::int64_t> unlabelled;
  o.array("categories").for_each_object([&](JsonObject& c) {
    const std::int64_t id = c.integer("id");
    const std::string name = c.string("name");
    if (!categories.emplace(id, name).second && !r.failed())
      return c.fail("category id " + std::to_string(id) + " is used twice");
    if (auto x = c.get("imdial")) {
      JsonObject m = r.object(*x, c.path_of("imdial"));
      if (auto flag = m.get("no_category"); flag && flag->is_bool() && bool(flag->get_bool().value_unsafe())) unlabelled.insert(id);
    }
    // (imdial's own "no category" entry says so; any other category has a name)
    if (!r.failed() && normalise_words(name).empty() && !unlabelled.count(id))
      r.fail(c.path_of("name"), "an empty category name");
  });
  std::size_t i = 0;
  o.array("images").for_each_object([&](JsonObject& m) {
    CocoFile::Image im;
    im.path = index_path("images", i++);
    im.id = m.integer("id");
    im.file_name = m.string("file_name");
    im.width = static_cast<int>(m.integer("width"));
    im.height = static_cast<int>(m.integer("height"));
    if (auto x = m.get("imdial")) {
      JsonObject e = r.object(*x, m.path_of("imdial"));
      im.sha256 = e.opt_string("sha256").value_or("");
      if (auto d = e.get("dialogues")) im.dialogues = r.array(*d, e.path_of("dialogues")).raw();
    }
    out.images.push_back(std::move(im));
  });
  std::set<std::int64_t> image_ids;
  for (const auto& im : out.images)
    if (!image_ids.insert(im.id).second && !r.failed()) r.fail(im.path + ".id", "image id " + std::to_string(im.id) + " is used twice");
  i = 0;
  o.array("annotations").for_each_object([&](JsonObject& a) {
    const std::string path = index_path("annotations", i++);
    Annotation ann;
    ann.path = path;
    const std::int64_t id = a.integer("id");
    ann.image_id = a.integer("image_id");
    const std::int64_t category = a.integer("category_id");
    JsonArray bbox = a.array("bbox");
    const std::vector<double> b = bbox.numbers();
    if (r.failed()) return;
    if (b.size() != 4) return r.fail(path + ".bbox", "a COCO bbox is [x, y, width, height]");
    if (!(b[2] > 0 && b[3] > 0))
      return r.fail(path + ".bbox", "width and height must be positive (bbox [x, y, width, height])");
    ann.box = {b[0], b[1], b[0] + b[2], b[1] + b[3]};
    if (auto x = a.get("imdial")) {  // imdial's exact corners, unless the bbox was edited since
      JsonObject e = r.object(*x, a.path_of("imdial"));
      const Box exact = e.box("box");
      if (!r.failed() && exact.x1 == b[0] && exact.y1 == b[1] && exact.width() == b[2] && exact.height() == b[3]) ann.box = exact;
    }
    if (!image_ids.count(ann.image_id)) return r.fail(path + ".image_id", "no image has id " + std::to_string(ann.image_id));
    if (!unlabelled.count(category)) {
      auto c = categories.find(category);
      if (c == categories.end()) return r.fail(path + ".category_id", "no category has id " + std::to_string(category));
      ann.category = c->second;
    }
    if (!out.annotations.emplace(id, ann).second) return r.fail(path + ".id", "annotation id " + std::to_string(id) + " is used twice");
    out.of_image[ann.image_id].push_back(id);
  });
  if (r.failed()) return r.error();
  return {};
}

// The records of an imdial-written COCO file: each image's dialogues, their regions from the
// annotations they name, paths rebased from the COCO file to the output.
void read_dialogues(const CocoFile& coco, std::string_view file, const FormatContext& ctx, LoadedDataset& out,
                    ConvertStats& stats) {
  std::vector<std::pair<std::int64_t, Record>> ordered;
  std::set<std::int64_t> named;  // annotations some dialogue names
  std::size_t without_dialogues = 0;
  std::map<std::string, std::string> id_at;  // dialogue id -> its path
  for (const CocoFile::Image& im : coco.images) {
    if (!im.dialogues) {
      ++without_dialogues;
      continue;
    }
    std::size_t j = 0;
    for (simdjson::dom::element d : *im.dialogues) {
      const std::string path = index_path(im.path + ".imdial.dialogues", j++);
      auto fail = [&](const std::string& field, const std::string& message) {
        out.errors.push_back(file_error(file, message, field.empty() ? path : path + "." + field));
      };
      simdjson::dom::object o;
      if (d.get(o) != simdjson::SUCCESS) {
        fail("", "a dialogue is an object");
        continue;
      }
      JsonWriter w;
      w.begin_object().key("imdial").value(kImdialVersion);
      std::optional<simdjson::dom::array> refs;
      std::int64_t order = std::numeric_limits<std::int64_t>::max();
      for (auto field : o) {
        if (field.key == "order") {
          if (field.value.get(order) != simdjson::SUCCESS) order = std::numeric_limits<std::int64_t>::max();
          continue;
        }
        if (field.key == "annotations") {
          simdjson::dom::array a;
          if (field.value.get(a) == simdjson::SUCCESS) refs = a;
          continue;
        }
        w.key(field.key).raw(simdjson::minify(field.value));
      }
      if (!refs) {
        fail("annotations", "missing (the ids of the dialogue's regions)");
        continue;
      }
      w.key("image").begin_object().key("file").value(rebase_path(ctx.input_path, ctx.output_path, im.file_name));
      w.key("width").value(im.width).key("height").value(im.height);
      if (!im.sha256.empty()) w.key("sha256").value(im.sha256);
      w.end_object();
      w.key("regions").begin_array();
      bool ok = true;
      std::size_t k = 0;
      for (simdjson::dom::element ref : *refs) {
        std::int64_t id = 0;
        auto a = ref.get(id) == simdjson::SUCCESS ? coco.annotations.find(id) : coco.annotations.end();
        if (a == coco.annotations.end() || a->second.image_id != im.id) {
          fail(index_path("annotations", k), "names no annotation of this image");
          ok = false;
          break;
        }
        w.begin_object().key("box").value(a->second.box);
        if (!a->second.category.empty()) w.key("category").value(a->second.category);
        w.end_object();
        named.insert(id);
        ++k;
      }
      if (!ok) continue;
      w.end_array().end_object();
      auto rec = parse_imdial_record(w.str());
      if (!rec) {
        fail(rec.error().field, rec.error().message);
        continue;
      }
      if (rec->cloud) rec->cloud->file = rebase_path(ctx.input_path, ctx.output_path, rec->cloud->file);
      if (auto [at, added] = id_at.emplace(rec->id, path); !added) {
        fail("id", "dialogue id '" + rec->id + "' is also " + at->second);
        continue;
      }
      ordered.emplace_back(order, std::move(*rec));
    }
  }
  // What the records cannot hold is said, not dropped silently.
  if (!out.records.empty() || !ordered.empty()) {
    if (without_dialogues)
      stats.warnings.push_back(std::to_string(without_dialogues) + " COCO images have no imdial dialogues: not in the output");
    if (const std::size_t unnamed = coco.annotations.size() - named.size())
      stats.warnings.push_back(std::to_string(unnamed) + " COCO annotations are no dialogue's region: not in the output "
                               "(--from coco --dataset D adds such boxes to D's records)");
  }
  // The IM-Dial file's order (dialogues without "order", from another tool, after, as they come).
  std::stable_sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [order, rec] : ordered) {
    out.records.push_back(std::move(rec));
    out.lines.push_back(0);
  }
}

// --from coco --dataset D: the COCO images matched to D's records (sha256, else the resolved
// file, else a file name only one of D's images has), each annotation appended to the regions of
// every record of its image unless the record already has that region.
void add_boxes_to_dataset(const CocoFile& coco, std::string_view file, const FormatContext& ctx, LoadedDataset& out,
                          ConvertStats& stats) {
  LoadedDataset d = read_imdial_file(ctx.dataset);
  if (!d.ok()) {
    out.errors = std::move(d.errors);
    return;
  }
  std::map<std::string, std::vector<std::size_t>> by_sha, by_file;
  std::map<std::string, std::set<std::string>> files_by_name;
  const auto data = std::filesystem::absolute(ctx.dataset);
  for (std::size_t i = 0; i < d.records.size(); ++i) {
    const Record& r = d.records[i];
    const std::string resolved = real_path(resolve_relative(data, r.image.file)).string();
    if (!r.image.sha256.empty()) by_sha[r.image.sha256].push_back(i);
    by_file[resolved].push_back(i);
    files_by_name[std::filesystem::path(resolved).filename().string()].insert(resolved);
  }
  const auto coco_file = std::filesystem::absolute(ctx.input_path.empty() ? std::filesystem::path(file) : ctx.input_path);
  std::size_t unmatched = 0, added = 0;
  for (const CocoFile::Image& im : coco.images) {
    const std::vector<std::size_t>* match = nullptr;
    if (!im.sha256.empty() && by_sha.count(im.sha256)) match = &by_sha[im.sha256];
    const std::string resolved = real_path(resolve_relative(coco_file, im.file_name)).string();
    if (!match && by_file.count(resolved)) match = &by_file[resolved];
    if (!match) {
      const auto& same_name = files_by_name[std::filesystem::path(im.file_name).filename().string()];
      if (same_name.size() > 1) {
        out.errors.push_back(file_error(file, "file name '" + im.file_name + "' matches " + std::to_string(same_name.size()) +
                                                  " images of " + ctx.dataset.string() + ": give the path as the dataset resolves it",
                                        im.path + ".file_name"));
        continue;
      }
      if (same_name.size() == 1) match = &by_file[*same_name.begin()];
    }
    if (!match) {
      ++unmatched;
      continue;
    }
    const Record& first = d.records[match->front()];
    if (first.image.width != im.width || first.image.height != im.height) {
      out.errors.push_back(file_error(file, std::to_string(im.width) + "x" + std::to_string(im.height) + " is not the size of record '" +
                                                first.id + "''s image (" + std::to_string(first.image.width) + "x" +
                                                std::to_string(first.image.height) + "): boxes of a resized image would land elsewhere",
                                      im.path + ".width"));
      continue;
    }
    auto of = coco.of_image.find(im.id);
    if (of == coco.of_image.end()) continue;
    bool bad_box = false;
    for (std::int64_t id : of->second) {
      const Annotation& a = coco.annotations.at(id);
      if (auto fault = box_fault(a.box, first.image.size())) {
        out.errors.push_back(file_error(file, "box " + to_string(a.box) + ": " + fault->message, a.path + ".bbox"));
        bad_box = true;
      }
    }
    if (bad_box) continue;
    for (std::size_t i : *match) {
      Record& r = d.records[i];
      for (std::int64_t id : of->second) {
        const Annotation& a = coco.annotations.at(id);
        Region g{a.box, a.category, std::nullopt};
        bool present = false;
        for (const Region& x : r.regions) present = present || (x.box == g.box && x.category == g.category);
        if (present) continue;
        r.regions.push_back(std::move(g));
        ++added;
      }
    }
  }
  if (!out.errors.empty()) return;
  if (coco.annotations.empty()) {  // nothing to add: D would be written again unchanged
    out.errors.push_back(file_error(file, "no detections (\"annotations\" is empty)", "annotations"));
    return;
  }
  if (unmatched) stats.warnings.push_back(std::to_string(unmatched) + " COCO images match no record of " + ctx.dataset.string());
  stats.warnings.push_back(std::to_string(added) + " boxes added to the records' regions (COCO scores are not kept)");
  for (Record& r : d.records) {
    rebase_record_paths(r, ctx.dataset, ctx.output_path);
    if (r.quant) add_quantized_view(r, Quantizer{r.quant->bins, parse_quant_mode(r.quant->mode).value()});
  }
  out.records = std::move(d.records);
  out.lines = std::move(d.lines);
}

}  // namespace

LoadedDataset read_coco(std::istream& in, std::string_view file, const FormatContext& ctx, ConvertStats& stats) {
  LoadedDataset out;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = std::move(ss).str();
  JsonDocument doc;
  if (auto s = doc.parse(text, file); !s) {
    out.errors.push_back(s.error());
    return out;
  }
  CocoFile coco;
  if (auto s = read_coco_file(doc.root(), coco); !s) {
    Error e = s.error();
    e.file = std::string(file);
    out.errors.push_back(std::move(e));
    return out;
  }
  if (!ctx.dataset.empty()) {
    add_boxes_to_dataset(coco, file, ctx, out, stats);
    return out;
  }
  read_dialogues(coco, file, ctx, out, stats);
  if (out.records.empty() && out.errors.empty())
    out.errors.push_back(file_error(file, "a COCO file without imdial's dialogues (images[].imdial): give --dataset D to add "
                                          "its boxes to D's records as regions"));
  return out;
}

}  // namespace imdial::converters
