// imdial diff (diff.h): a field-by-field comparison of the records two files share by id.
#include "imdial/validators/diff.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <variant>

#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/text.h"

namespace imdial::validators {
namespace {

std::string indices_json(const std::vector<int>& v) {
  JsonWriter w;
  w.begin_array();
  for (int i : v) w.value(i);
  w.end_array();
  return w.take();
}

class Differ {
 public:
  std::vector<FieldChange> out;

  void text(const std::string& field, const std::string& a, const std::string& b) {
    if (a != b) out.push_back({FieldChange::kText, field, a, b, 0});
  }
  void value(const std::string& field, const std::string& a, const std::string& b) {
    if (a != b) out.push_back({FieldChange::kValue, field, a, b, 0});
  }
  void box(const std::string& field, const Box& a, const Box& b) {
    if (a == b) return;
    double moved = 0;
    for (int k = 0; k < 4; ++k) moved = std::max(moved, std::abs(a.corners()[k] - b.corners()[k]));
    out.push_back({FieldChange::kBox, field, to_string(a), to_string(b), moved});
  }
};

std::string region_text(const Region& g) { return to_string(g.box) + (g.category.empty() ? "" : " '" + g.category + "'"); }

}  // namespace

std::vector<FieldChange> diff_records(const Record& a, const Record& b) {
  Differ d;
  d.value("split", std::string(to_string(a.split)), std::string(to_string(b.split)));
  d.text("image.file", a.image.file, b.image.file);
  d.value("image.size", std::to_string(a.image.width) + "x" + std::to_string(a.image.height),
          std::to_string(b.image.width) + "x" + std::to_string(b.image.height));
  d.value("image.sha256", a.image.sha256, b.image.sha256);
  d.value("cloud", a.cloud ? a.cloud->file : "none", b.cloud ? b.cloud->file : "none");
  const std::size_t common = std::min(a.regions.size(), b.regions.size());
  for (std::size_t i = 0; i < common; ++i) {
    const std::string f = "regions[" + std::to_string(i) + "]";
    d.box(f + ".box", a.regions[i].box, b.regions[i].box);
    d.text(f + ".category", a.regions[i].category, b.regions[i].category);
  }
  for (std::size_t i = common; i < a.regions.size(); ++i)
    d.value("regions[" + std::to_string(i) + "]", region_text(a.regions[i]), "removed");
  for (std::size_t i = common; i < b.regions.size(); ++i)
    d.value("regions[" + std::to_string(i) + "]", "added", region_text(b.regions[i]));
  d.text("utterance", a.utterance, b.utterance);
  d.value("candidates", indices_json(a.candidates), indices_json(b.candidates));
  const std::size_t rounds = std::min(a.rounds.size(), b.rounds.size());
  for (std::size_t n = 0; n < rounds; ++n) {
    const std::string f = "rounds[" + std::to_string(n) + "]";
    d.value(f + ".ask", std::to_string(a.rounds[n].ask), std::to_string(b.rounds[n].ask));
    d.text(f + ".question", a.rounds[n].question, b.rounds[n].question);
    d.text(f + ".answer", a.rounds[n].answer, b.rounds[n].answer);
    d.value(f + ".candidates", indices_json(a.rounds[n].candidates), indices_json(b.rounds[n].candidates));
  }
  if (a.rounds.size() != b.rounds.size())
    d.value("rounds", std::to_string(a.rounds.size()) + " rounds", std::to_string(b.rounds.size()) + " rounds");
  d.value("target", std::to_string(a.target), std::to_string(b.target));
  auto quant = [](const Record& r) { return r.quant ? std::to_string(r.quant->bins) + " " + r.quant->mode : std::string("none"); };
  d.value("quant", quant(a), quant(b));
  // The rest, each on its own: the cloud's details, the regions' quantised view, the provenance.
  auto cloud = [](const CloudRef& c) {
    JsonWriter w;
    w.begin_object().key("format").value(to_string(c.format));
    if (c.intrinsics) write_intrinsics(w.key("intrinsics"), *c.intrinsics);
    if (c.depth_scale) w.key("depth_scale").value(*c.depth_scale);
    w.end_object();
    return w.take();
  };
  if (a.cloud && b.cloud) d.value("cloud.format", cloud(*a.cloud), cloud(*b.cloud));
  for (std::size_t i = 0; i < common; ++i) {
    auto bins = [](const Region& g) {
      return g.bins ? indices_json({(*g.bins)[0], (*g.bins)[1], (*g.bins)[2], (*g.bins)[3]}) : std::string("none");
    };
    d.value("regions[" + std::to_string(i) + "].bins", bins(a.regions[i]), bins(b.regions[i]));
  }
  auto source = [](const Record& r) {
    JsonWriter w;
    w.begin_object();
    for (const auto& [k, v] : r.source) {
      w.key(k);
      std::visit([&](const auto& x) { w.value(x); }, v);
    }
    w.end_object();
    return w.take();
  };
  d.value("source", source(a), source(b));
  return d.out;
}

Result<DatasetDiff> diff_datasets(const std::filesystem::path& a, const std::filesystem::path& b) {
  LoadedDataset da = read_imdial_file(a);
  if (!da.ok()) return da.errors.front();
  LoadedDataset db = read_imdial_file(b);
  if (!db.ok()) return db.errors.front();
  DatasetDiff out;
  out.a = a;
  out.b = b;
  out.a_records = da.records.size();
  out.b_records = db.records.size();
  std::unordered_map<std::string, std::size_t> in_a, in_b;
  for (std::size_t i = 0; i < da.records.size(); ++i) in_a.emplace(da.records[i].id, i);
  for (std::size_t i = 0; i < db.records.size(); ++i) in_b.emplace(db.records[i].id, i);
  for (const Record& r : da.records)
    if (!in_b.count(r.id)) out.removed.push_back(r.id);
  for (const Record& r : db.records) {
    auto it = in_a.find(r.id);
    if (it == in_a.end()) {
      out.added.push_back(r.id);
      continue;
    }
    // Paths are compared by the file they reach: B's as they would read from A's folder (two
    // versions in different folders name the same image differently).
    Record here = r;
    rebase_record_paths(here, b, a);
    auto changes = diff_records(da.records[it->second], here);
    for (FieldChange& c : changes) {  // shown as B stores them
      const bool image = c.field == "image.file", cloud = c.field == "cloud";
      if (!image && !cloud) continue;
      const std::string stored = image ? r.image.file : r.cloud ? r.cloud->file : "none";
      const std::string was = image ? da.records[it->second].image.file
                                    : da.records[it->second].cloud ? da.records[it->second].cloud->file : "none";
      c.after = stored == was ? stored + " (from " + b.parent_path().string() + ": another file)" : stored;
    }
    if (changes.empty()) ++out.unchanged;
    else out.changed.push_back({r.id, std::move(changes)});
  }
  return out;
}

namespace {

std::string quoted(const std::string& s) {
  JsonWriter w;
  w.value(s);
  return w.take();
}

std::string number(double v) {
  JsonWriter w;
  w.value(v);
  return w.take();
}

std::size_t field_count(const DatasetDiff& d) {
  std::size_t n = 0;
  for (const auto& c : d.changed) n += c.changes.size();
  return n;
}

}  // namespace

std::string format_diff_text(const DatasetDiff& d) {
  std::string out;
  for (const auto& id : d.removed) out += "- " + id + " (removed)\n";
  for (const auto& id : d.added) out += "+ " + id + " (added)\n";
  for (const auto& c : d.changed)
    for (const FieldChange& f : c.changes) {
      out += "~ " + c.id + ": " + f.field + ": ";
      if (f.kind == FieldChange::kBox) out += "moved by up to " + number(f.moved) + " px (" + f.before + " -> " + f.after + ")\n";
      else if (f.kind == FieldChange::kText) out += quoted(f.before) + " -> " + quoted(f.after) + "\n";
      else out += f.before + " -> " + f.after + "\n";
    }
  out += plural(d.a_records, "record") + " in " + d.a.string() + ", " + std::to_string(d.b_records) + " in " + d.b.string() +
         ": " + std::to_string(d.added.size()) + " added, " + std::to_string(d.removed.size()) + " removed, " +
         std::to_string(d.changed.size()) + " changed (" + plural(field_count(d), "field") + "), " +
         std::to_string(d.unchanged) + " unchanged\n";
  return out;
}

std::string format_diff_json(const DatasetDiff& d) {
  JsonWriter w;
  w.begin_object().key("a").value(d.a.string()).key("b").value(d.b.string());
  w.key("a_records").value(static_cast<std::int64_t>(d.a_records)).key("b_records").value(static_cast<std::int64_t>(d.b_records));
  w.key("added").begin_array();
  for (const auto& id : d.added) w.value(id);
  w.end_array().key("removed").begin_array();
  for (const auto& id : d.removed) w.value(id);
  w.end_array().key("changed").begin_array();
  for (const auto& c : d.changed) {
    w.begin_object().key("id").value(c.id).key("changes").begin_array();
    for (const FieldChange& f : c.changes) {
      w.begin_object().key("field").value(f.field);
      w.key("kind").value(f.kind == FieldChange::kBox ? "box" : f.kind == FieldChange::kText ? "text" : "value");
      w.key("before").value(f.before).key("after").value(f.after);
      if (f.kind == FieldChange::kBox) w.key("moved_px").value(f.moved);
      w.end_object();
    }
    w.end_array().end_object();
  }
  w.end_array();
  w.key("summary").begin_object().key("added").value(static_cast<std::int64_t>(d.added.size()));
  w.key("removed").value(static_cast<std::int64_t>(d.removed.size())).key("changed").value(static_cast<std::int64_t>(d.changed.size()));
  w.key("fields").value(static_cast<std::int64_t>(field_count(d))).key("unchanged").value(static_cast<std::int64_t>(d.unchanged));
  w.end_object().end_object();
  return w.take();
}

}  // namespace imdial::validators
