// recorded:FILE replays module trips written by RecordingBackend (--record FILE). One line per
// trip: {"record": ID, "trip": K, "calls": [...], "results": [...]}. A replayed request must equal
// the recorded one exactly, so a changed setting is reported rather than silently answered.
#include <fstream>
#include <map>
#include <sstream>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/runtime/modules.h"
#include "wire.h"

namespace imdial::runtime {
namespace {

struct Trip {
  std::string calls_json;  // canonical (re-written) calls
  std::vector<ModuleCall> calls;
  std::vector<ModuleResult> results;
};

std::string calls_json(const std::vector<ModuleCall>& calls) {
  JsonWriter w;
  wire::write_calls(w, calls);
  return w.take();
}

class ReplayBackend : public ModuleBackend {
 public:
  ReplayBackend(std::string file, std::map<std::string, std::vector<Trip>> trips)
      : file_(std::move(file)), trips_by_id_(std::move(trips)) {
    // The replay declares what the recorded run's backend declared, so the runtime makes the same
    // requests: it resolved question refs exactly when it was sent some, and it had per-box
    // propose scores exactly when no trip is a lone score call (SilentGrasp's and GDH's rescoring,
    // which no other trip is).
    for (const auto& [id, list] : trips_by_id_)
      for (const Trip& t : list) {
        for (const ModuleCall& c : t.calls) question_refs_ = question_refs_ || c.question_from.has_value();
        if (t.calls.size() == 1 && t.calls[0].kind == CallKind::kScore) propose_scores_ = false;
      }
  }
  bool resolves_question_refs() const override { return question_refs_; }
  bool propose_scores_are_vg_scores() const override { return propose_scores_; }

  Result<std::vector<ModuleResult>> call(const Scene& scene, const std::vector<ModuleCall>& calls) override {
    auto it = trips_by_id_.find(scene.id);
    std::size_t& next = next_[scene.id];
    const std::string where = "record " + scene.id + ", trip " + std::to_string(next);
    Error e;
    e.file = file_;
    if (it == trips_by_id_.end() || next >= it->second.size()) {
      e.message = where + ": not in the recording (a different dataset or more rounds than recorded?)";
      return e;
    }
    const Trip& t = it->second[next];
    if (t.calls_json != calls_json(calls)) {
      e.message = where + ": the request differs from the recorded one (different settings, seed or modules?)";
      return e;
    }
    ++next;
    ++trips_;
    return t.results;
  }

 private:
  std::string file_;
  std::map<std::string, std::vector<Trip>> trips_by_id_;
  std::map<std::string, std::size_t> next_;
  bool question_refs_ = false;
  bool propose_scores_ = true;
};

}  // namespace

Result<std::unique_ptr<ModuleBackend>> open_recorded_backend(const std::filesystem::path& file) {
  auto text = read_input(file, "a recording (JSON Lines)");
  if (!text) return text.error();
  std::map<std::string, std::vector<Trip>> trips;
  std::istringstream in(*text);
  std::string line;
  std::int64_t n = 0;
  simdjson::dom::parser parser;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    auto located = [&](Error err) {
      err.file = file.string();
      err.line = n;
      return err;
    };
    simdjson::dom::element root;
    if (auto err = parser.parse(line).get(root)) return located(make_error(describe_json_error(err)));
    FieldReader r;
    JsonObject o = r.object(root, "");
    std::string id = o.string("record");
    const std::int64_t k = o.integer("trip");
    Trip t;
    if (auto c = o.get("calls")) t.calls = wire::read_calls(r, *c, "calls");
    else o.required("calls");
    if (auto res = o.get("results"); res && !r.failed()) t.results = wire::read_results(r, *res, t.calls, "results", false);
    else o.required("results");
    o.no_other_keys();
    if (r.failed()) return located(r.error());
    auto& list = trips[id];
    if (k != static_cast<std::int64_t>(list.size()))
      return located(make_error("trip " + std::to_string(k) + " of record " + id + " out of order (expected " +
                                    std::to_string(list.size()) + ")",
                                "trip"));
    t.calls_json = calls_json(t.calls);
    list.push_back(std::move(t));
  }
  return std::unique_ptr<ModuleBackend>(new ReplayBackend(file.string(), std::move(trips)));
}

Result<std::vector<ModuleResult>> RecordingBackend::call(const Scene& scene, const std::vector<ModuleCall>& calls) {
  auto results = inner_->call(scene, calls);
  if (!results) return results;
  ++trips_;
  std::size_t k = 0;
  bool found = false;
  for (auto& [id, count] : counters_)
    if (id == scene.id) {
      k = count++;
      found = true;
    }
  if (!found) counters_.emplace_back(scene.id, 1);
  JsonWriter w;
  w.begin_object().key("record").value(scene.id).key("trip").value(static_cast<std::int64_t>(k)).key("calls");
  wire::write_calls(w, calls);
  w.key("results");
  wire::write_results(w, *results, calls);
  w.end_object();
  lines_.push_back(w.take());
  return results;
}

std::string RecordingBackend::text() const {
  std::string bytes;
  for (const auto& l : lines_) {
    bytes += l;
    bytes += '\n';
  }
  return bytes;
}

Status RecordingBackend::save(const std::filesystem::path& file) const { return write_file_atomically(file, text()); }

}  // namespace imdial::runtime
