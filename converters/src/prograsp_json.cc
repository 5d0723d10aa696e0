#include "imdial/converters/prograsp_json.h"

#include <algorithm>
#include <istream>
#include <map>
#include <ostream>
#include <sstream>

#include "imdial/formats/image.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"

namespace imdial::converters {
namespace {

std::string image_file_for(const std::string& image_name, const FormatContext& ctx) {
  if (ctx.images_dir.empty()) return image_name;
  std::filesystem::path img = ctx.images_dir / image_name;
  std::filesystem::path base = ctx.output_path.empty() ? std::filesystem::current_path()
                                                       : std::filesystem::absolute(ctx.output_path).parent_path();
  std::error_code ec;
  auto rel = std::filesystem::relative(std::filesystem::absolute(img), base, ec);
  return ec || rel.empty() ? img.string() : rel.generic_string();
}

}  // namespace

LoadedDataset read_prograsp_json(std::istream& in, std::string_view file_name, const FormatContext& ctx) {
  LoadedDataset out;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = std::move(ss).str();
  JsonDocument doc;
  if (auto s = doc.parse(text, file_name); !s) {
    out.errors.push_back(s.error());
    return out;
  }
  auto fail = [&](Error e) {
    e.file = std::string(file_name);
    out.errors.push_back(std::move(e));
  };
  simdjson::dom::array list;
  if (doc.root().get(list) != simdjson::SUCCESS) {
    fail(make_error(std::string("expected a JSON list of dialogues, got ") + std::string(json_type_name(doc.root()))));
    return out;
  }
  std::map<std::string, ImageInfo> image_cache;  // each image opened once
  std::size_t index = 0;
  for (auto item : list) {
    const std::size_t i = index++;
    FieldReader r;
    JsonObject o = r.object(item, index_path("", i));
    Record rec;
    rec.id = std::string(to_string(ctx.split)) + "-" + std::to_string(i);
    rec.split = ctx.split;
    rec.utterance = o.string("instruction");
    JsonArray cands = o.array("bbox_cands");
    if (cands.valid()) {
      std::size_t k = 0;
      for (auto b : cands.raw()) {
        const Box box = r.box(b, index_path(cands.path(), k++));
        if (r.failed()) break;
        rec.regions.push_back(Region{box, {}, std::nullopt});
        rec.candidates.push_back(static_cast<int>(rec.regions.size() - 1));
      }
    }
    rec.target = o.index("gt_bbox");
    if (o.valid() && rec.target >= static_cast<int>(rec.regions.size()))
      r.fail(o.path_of("gt_bbox"), "index " + std::to_string(rec.target) + " out of range (" +
                                       std::to_string(rec.regions.size()) + " bbox_cands)");
    auto q = o.opt_string("question1");
    auto a = o.opt_string("answer1");
    const std::string image_name = o.string("image_name");
    o.no_other_keys();
    if (!r.failed()) {
      const bool has_q = q && !q->empty(), has_a = a && !a->empty();
      if (has_q != has_a)
        r.fail(o.path_of(has_q ? "answer1" : "question1"), "empty or missing while the other half of the round is set");
      else if (has_q && rec.regions.empty())
        r.fail(o.path_of("bbox_cands"), "empty, but a question needs a region to ask about");
      else if (has_q)
        rec.rounds.push_back(Round{0, *q, *a, {rec.target}});
      if (!r.failed() && image_name.empty()) r.fail(o.path_of("image_name"), "empty");
      // The writer keeps the file name only, so a name ending in '/', "." or ".." would not come back.
      if (const auto last = std::filesystem::path(image_name).filename(); !r.failed() && (last.empty() || last == "." || last == ".."))
        r.fail(o.path_of("image_name"), "'" + image_name + "' does not end in a file name");
    }
    if (r.failed()) {
      fail(r.error());
      continue;
    }
    rec.image.file = image_file_for(image_name, ctx);
    if (!ctx.images_dir.empty()) {
      auto it = image_cache.find(image_name);
      if (it == image_cache.end()) {
        auto info = read_image_info(ctx.images_dir / image_name);
        if (!info) {
          Error e = info.error();
          e.field = index_path("", i) + ".image_name";
          out.errors.push_back(std::move(e));
          continue;
        }
        it = image_cache.emplace(image_name, *info).first;
      }
      rec.image.width = it->second.size.width;
      rec.image.height = it->second.size.height;
      rec.image.sha256 = it->second.sha256;
    } else {
      rec.image.width = ctx.image_size.width;
      rec.image.height = ctx.image_size.height;
    }
    rec.source = {{"format", std::string("prograsp")}, {"index", static_cast<std::int64_t>(i)}};
    out.records.push_back(std::move(rec));
    out.lines.push_back(0);
  }
  return out;
}

Status write_prograsp_json(std::ostream& out, const std::vector<Record>& records, const FormatContext&,
                           ConvertStats& stats) {
  JsonWriter w(JsonWriter::Style::kPython);
  w.begin_array();
  for (const Record& rec : records) {
    std::vector<int> order = rec.candidates;
    if (!rec.rounds.empty()) {
      // The reference trains the questioner on bbox_cands[0]: put r^q_1 there.
      auto it = std::find(order.begin(), order.end(), rec.rounds[0].ask);
      if (it != order.end()) std::rotate(order.begin(), it, it + 1);
      else stats.warnings.push_back(rec.id + ": rounds[0].ask is not in R_0; bbox_cands[0] is not the asked region");
      if (rec.rounds.size() > 1)
        stats.warnings.push_back(rec.id + ": " + std::to_string(rec.rounds.size()) +
                                 " rounds; prograsp JSON holds only the first");
    }
    auto t = std::find(order.begin(), order.end(), rec.target);
    if (t == order.end()) {
      stats.warnings.push_back(rec.id + ": target is not in R_0; appended to bbox_cands");
      order.push_back(rec.target);
      t = order.end() - 1;
    }
    w.begin_object();
    w.key("instruction").value(rec.utterance);
    w.key("bbox_cands").begin_array();
    for (int idx : order) {
      const Box& b = rec.regions.at(static_cast<std::size_t>(idx)).box;
      w.value(b);
    }
    w.end_array();
    w.key("gt_bbox").value(static_cast<std::int64_t>(t - order.begin()));
    if (!rec.rounds.empty()) {
      w.key("question1").value(rec.rounds[0].question);
      w.key("answer1").value(rec.rounds[0].answer);
    }
    w.key("image_name").value(std::filesystem::path(rec.image.file).filename().string());
    w.end_object();
  }
  w.end_array();
  out << w.str() << '\n';
  return {};
}

}  // namespace imdial::converters
