// Back to Label Studio: each IM-Dial record becomes one import task whose prediction holds the
// dialogue in the imdial.xml schema (stage boxes in percent, texts, per-region categories, and
// "same_object" relations tying each redrawn stage box to its region's first box).
#include "imdial/converters/labelstudio.h"

#include <algorithm>
#include <cstdio>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"

namespace imdial::converters {

Status TasksOptions::check() const {
  if (input.empty()) return make_error("no dataset file", "DATASET");
  if (output.empty()) return make_error("no output file", "-o");
  if (image_url.empty()) return make_error("no image URL prefix (e.g. /data/local-files/?d=images/)", "--image-url");
  return {};
}

namespace {

void write_rect(JsonWriter& w, const std::string& id, const LabelStudioMapping& m, const Box& b, Size size,
                const std::string* label, const std::string* text_control, const std::string& text) {
  const double W = size.width, H = size.height;
  w.begin_object();
  w.key("id").value(id);
  w.key("type").value(label ? "rectanglelabels" : "textarea");
  w.key("from_name").value(label ? m.box_control : *text_control);
  w.key("to_name").value(m.image_tag);
  w.key("original_width").value(size.width).key("original_height").value(size.height);
  w.key("image_rotation").value(0);
  w.key("value").begin_object();
  // Percent of the image; ingest turns them back with x * W / 100 and (x + width) * W / 100.
  w.key("x").value(b.x1 / W * 100).key("y").value(b.y1 / H * 100);
  w.key("width").value((b.x2 - b.x1) / W * 100).key("height").value((b.y2 - b.y1) / H * 100);
  w.key("rotation").value(0);
  if (label) w.key("rectanglelabels").begin_array().value(*label).end_array();
  else w.key("text").begin_array().value(text).end_array();
  w.end_object();
  w.end_object();
}

void write_text(JsonWriter& w, const std::string& id, const std::string& control, const std::string& to,
                const std::string& text) {
  w.begin_object();
  w.key("id").value(id).key("type").value("textarea").key("from_name").value(control).key("to_name").value(to);
  w.key("value").begin_object().key("text").begin_array().value(text).end_array().end_object();
  w.end_object();
}

std::string file_name_of(const std::string& path) {
  auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

Result<std::string> labelstudio_tasks_json(const std::vector<Record>& records, const TasksOptions& options,
                                           const LabelStudioMapping& m, std::vector<std::string>& warnings) {
  using K = BoxRole::Kind;
  JsonWriter w;
  w.begin_array();
  for (const Record& rec : records) {
    const Size size = rec.image.size();
    // Roles of each region, split into the stage boxes the schema draws.
    const std::size_t n = rec.regions.size();
    std::vector<std::vector<std::vector<BoxRole>>> stage_boxes(n);  // per region: a role set per box
    std::vector<bool> in_r0(n, false);
    for (int c : rec.candidates) in_r0[static_cast<std::size_t>(c)] = true;
    for (std::size_t i = 0; i < n; ++i) {
      const bool target = rec.target == static_cast<int>(i);
      std::vector<BoxRole> first;
      if (in_r0[i]) first.push_back({K::kCandidate, 0});
      if (target) first.push_back({K::kTarget, 0});
      if (!first.empty()) stage_boxes[i].push_back(first);
    }
    for (std::size_t r = 0; r < rec.rounds.size(); ++r) {
      const int round = static_cast<int>(r) + 1;
      stage_boxes[static_cast<std::size_t>(rec.rounds[r].ask)].push_back({{K::kAsk, round}});
      for (int c : rec.rounds[r].candidates) stage_boxes[static_cast<std::size_t>(c)].push_back({{K::kCandidate, round}});
    }
    w.begin_object();
    // Label Studio assigns its own ids on import; this one only names the task until then.
    w.key("id").value(static_cast<std::int64_t>(&rec - records.data() + 1));
    w.key("data").begin_object();
    w.key(m.image_key).value(options.image_url + file_name_of(rec.image.file));
    if (!m.record_id_key.empty()) w.key(m.record_id_key).value(rec.id);
    if (!m.split_key.empty()) w.key(m.split_key).value(to_string(rec.split));
    if (!m.cloud_key.empty() && rec.cloud) w.key(m.cloud_key).value((options.cloud_url.empty() ? options.image_url : options.cloud_url) + file_name_of(rec.cloud->file));
    w.end_object();
    w.key("predictions").begin_array().begin_object();
    w.key("model_version").value(options.model_version);
    w.key("result").begin_array();
    std::vector<std::pair<std::string, std::string>> links;
    for (std::size_t i = 0; i < n; ++i) {
      const Region& g = rec.regions[i];
      if (stage_boxes[i].empty()) {
        warnings.push_back(rec.id + ": regions[" + std::to_string(i) + "] is in no role; not written");
        continue;
      }
      std::string first_id;
      for (std::size_t b = 0; b < stage_boxes[i].size(); ++b) {
        auto roles = stage_boxes[i][b];
        const std::string* label = m.label_for(roles);
        if (!label && roles.size() == 1 && roles[0].kind == K::kTarget) {
          // A target outside R_0: the schema only has "target and R_0" (lossy, counted).
          label = m.label_for({{K::kCandidate, 0}, {K::kTarget, 0}});
          if (label) warnings.push_back(rec.id + ": the target is not in R_0; written as " + *label + " (adds it to R_0)");
        }
        if (!label) {
          std::string names;
          for (const auto& r : roles) names += (names.empty() ? "" : "+") + to_string(r);
          return make_error("the mapping has no label for the roles " + names, rec.id);
        }
        char id[48];
        std::snprintf(id, sizeof id, "r%zu_%zu", i, b);
        write_rect(w, id, m, g.box, size, label, nullptr, {});
        if (b == 0) first_id = id;
        else links.emplace_back(id, first_id);
      }
      if (!g.category.empty() && !m.category_control.empty())
        write_rect(w, first_id, m, g.box, size, nullptr, &m.category_control, g.category);
    }
    auto text = [&](const TextRole& role, const std::string& value, const std::string& id) -> Status {
      if (value.empty()) return {};
      const std::string control = m.text_control_for(role);
      if (control.empty()) return make_error("the mapping has no text control for " + to_string(role), rec.id);
      write_text(w, id, control, m.image_tag, value);
      return {};
    };
    if (auto s = text({TextRole::Kind::kUtterance, 0}, rec.utterance, "utterance"); !s) return s.error();
    for (std::size_t r = 0; r < rec.rounds.size(); ++r) {
      const int round = static_cast<int>(r) + 1;
      if (auto s = text({TextRole::Kind::kQuestion, round}, rec.rounds[r].question, "question" + std::to_string(round)); !s)
        return s.error();
      if (auto s = text({TextRole::Kind::kAnswer, round}, rec.rounds[r].answer, "answer" + std::to_string(round)); !s)
        return s.error();
    }
    for (const auto& [from, to] : links) {
      w.begin_object().key("type").value("relation").key("from_id").value(from).key("to_id").value(to);
      w.key("direction").value("right");
      if (!m.link_relations.empty()) w.key("labels").begin_array().value(m.link_relations[0]).end_array();
      w.end_object();
    }
    w.end_array();
    w.end_object().end_array();
    w.end_object();
  }
  w.end_array();
  return w.take();
}

TasksReport labelstudio_tasks(const TasksOptions& options) {
  TasksReport rep;
  if (auto s = options.check(); !s) {
    rep.errors.push_back(s.error());
    return rep;
  }
  LabelStudioMapping mapping = default_labelstudio_mapping();
  if (!options.mapping_file.empty()) {
    auto m = read_labelstudio_mapping(options.mapping_file);
    if (!m) {
      rep.errors.push_back(m.error());
      return rep;
    }
    mapping = std::move(*m);
  }
  LoadedDataset data = read_imdial_file(options.input);
  if (!data.ok()) {
    rep.errors = std::move(data.errors);
    return rep;
  }
  auto text = labelstudio_tasks_json(data.records, options, mapping, rep.warnings);
  if (!text) {
    Error e = text.error();
    e.file = options.input.string();
    rep.errors.push_back(std::move(e));
    return rep;
  }
  if (auto s = write_file_atomically(options.output, *text + "\n"); !s) {
    rep.errors.push_back(s.error());
    return rep;
  }
  rep.tasks = data.records.size();
  return rep;
}

}  // namespace imdial::converters
