// The evaluation itself, shared by evaluate() (records in memory, evaluate.cc) and run_eval()
// (files read on several threads, run_eval.cc). Private to eval/src.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "imdial/eval/evaluate.h"
#include "imdial/eval/score.h"
#include "imdial/formats/id_index.h"
#include "imdial/formats/record.h"

namespace imdial::eval::internal {

// What the evaluator keeps of a record: run_eval reads the dataset into these, not into Records.
struct Target {
  std::string id;
  Split split = Split::kUnassigned;
  Box box;
  std::string category;  // category_of()
  std::size_t initial_candidates = 0;  // |R_0|: ambiguous when >= 2 (--by ambiguity)
};

// Grasp success counts hits at this threshold (the paper's object discovery).
inline constexpr double kGraspTau = 0.5;

// A dialogue's grasp outcome from a GRASPS.jsonl line (grasps.cc).
enum class GraspOutcome : std::int8_t { kNoLine, kNotGraspable, kGraspable };

// The target of a record whose target index is in range.
Target target_of(const Record& record);

// The targets options.selected keeps (all without a selection); the ids of the others go to `outside`.
inline std::vector<Target> select_targets(std::vector<Target> targets, const EvalOptions& o, std::set<std::string>& outside) {
  if (!o.selected) return targets;
  std::vector<Target> kept;
  for (Target& t : targets) {
    if (o.selected->count(t.id)) kept.push_back(std::move(t));
    else outside.insert(std::move(t.id));
  }
  return kept;
}

// A parsed prediction scored against its record; built on any thread, placed in input order.
struct Prepared {
  std::optional<std::size_t> record;  // nullopt: the id is not in the dataset
  std::string id, method, settings_json;
  std::size_t rounds = 0;
  PredictionScore scored;
  std::int64_t line = 0;
};

// A placed prediction: its score and where it came from (for "second prediction" messages).
struct Slot {
  PredictionScore scored;  // scored.present: a prediction was placed here
  std::uint32_t file = 0;
  std::int64_t line = 0;
};

// The evaluation in three steps: prepare() each prediction (thread-safe, read-only), place() the
// prepared ones in input order (methods, duplicates, errors), finish() the report. Only scores
// are kept per (method, record), so memory does not grow with the predictions' size.
class Evaluator {
 public:
  // Later records with an id seen before are not indexed; duplicate_ids() lists them.
  Evaluator(std::vector<Target> targets, const EvalOptions& o) : targets_(std::move(targets)), o_(o) {
    by_id_.build(id_of_, targets_.size(), duplicates_);
  }
  const std::vector<std::size_t>& duplicate_ids() const { return duplicates_; }
  const std::string& id(std::size_t record) const { return targets_[record].id; }

  // `hint`: the record after the previous prediction's (predictions usually follow the dataset's
  // order, so the id index is rarely needed); updated.
  Prepared prepare(const Prediction& p, std::size_t& hint) const {
    Prepared out;
    out.id = p.id;
    out.method = p.method.empty() ? o_.method : p.method;
    out.settings_json = p.settings_json;
    out.rounds = p.rounds.size();
    out.line = p.line;
    if (hint < targets_.size() && targets_[hint].id == p.id) {
      out.record = hint;
    } else if (auto found = by_id_.find(id_of_, p.id)) {
      out.record = *found;
    }
    if (out.record) {
      hint = *out.record + 1;
      if (p.rounds.size() <= PredictionScore::kMaxRounds)
        out.scored = score_prediction(p, targets_[*out.record].box, o_.thresholds, o_.efficiency, o_.iou);
    }
    return out;
  }

  void place(Prepared&& p, std::string_view file) {
    auto at = [&](std::string field, std::string message) {
      Error e = make_error(std::move(message), std::move(field));
      e.file = std::string(file);
      e.line = p.line;
      errors_.push_back(std::move(e));
    };
    if (!p.record && outside_.count(p.id)) {
      ++ignored_;
      return;
    }
    if (!p.record) return at("id", "'" + p.id + "' is not a record of the dataset");
    if (p.rounds > PredictionScore::kMaxRounds)
      return at("rounds", "at most " + std::to_string(PredictionScore::kMaxRounds) + " rounds are supported (id '" + p.id + "')");
    if (p.method.empty()) return at("method", "no method name (id '" + p.id + "')");
    auto [it, added] = method_index_.emplace(p.method, methods_.size());
    if (added) {
      methods_.push_back(p.method);
      method_settings_.emplace_back();
      placed_.emplace_back(targets_.size());
      max_rounds_.push_back(0);
      evaluated_.emplace_back().fill(false);
    }
    const std::size_t m = it->second;
    Slot& slot = placed_[m][*p.record];
    if (slot.scored.present) {
      // Two runs under one method name repeat every id: one error per pair of files, with the count
      // and the fix (filled in by finish()), at the first repeat.
      const auto key = std::make_tuple(p.method, slot.file, std::string(file));
      auto [d, first] = repeats_.try_emplace(key);
      if (first) {
        d->second.error_index = errors_.size();
        at("id", "second prediction for '" + p.id + "' of method '" + p.method + "' (first at " + files_[slot.file] +
                     ":" + std::to_string(slot.line) + ")");
      }
      ++d->second.count;
      return;
    }
    slot.scored = p.scored;
    slot.file = file_index(file);
    slot.line = p.line;
    max_rounds_[m] = std::max(max_rounds_[m], p.rounds);
    evaluated_[m][static_cast<std::size_t>(targets_[*p.record].split)] = true;
    if (method_settings_[m].empty()) method_settings_[m] = std::move(p.settings_json);
  }

  void add_malformed(Error e) { malformed_.push_back(std::move(e)); }
  // The ids of the dataset's records that --where / --ids left out: their predictions (and grasp
  // lines) are counted and ignored, not errors.
  void set_outside(std::set<std::string> ids) { outside_ = std::move(ids); }

  // Reads `imdial replay -o` output for the predictions file options.predictions[file]: one
  // outcome per record, joined by id (grasps.cc). Its errors are input errors.
  void add_grasps_file(std::size_t file, const std::filesystem::path& path);

  EvalResult finish(std::vector<std::string> files);

 private:
  std::uint32_t file_index(std::string_view file) {
    if (files_.empty() || files_.back() != file) {
      auto found = std::find(files_.begin(), files_.end(), file);
      if (found != files_.end()) return static_cast<std::uint32_t>(found - files_.begin());
      files_.emplace_back(file);
    }
    return static_cast<std::uint32_t>(files_.size() - 1);
  }

  std::vector<Target> targets_;
  const EvalOptions& o_;
  struct IdOf {
    const std::vector<Target>* targets;
    std::string_view operator()(std::size_t i) const { return (*targets)[i].id; }
  } id_of_{&targets_};
  IdIndex by_id_;
  std::map<std::string, std::size_t> method_index_;
  std::vector<std::string> methods_, method_settings_;
  std::vector<std::vector<Slot>> placed_;  // [method][record]
  std::vector<std::size_t> max_rounds_;
  std::vector<std::array<bool, 6>> evaluated_;  // [method][split]: the method was run on it
  std::vector<std::string> files_;
  std::vector<Error> malformed_, errors_;
  struct Duplicates {
    std::size_t error_index = 0;  // in errors_
    std::size_t count = 0;
  };
  std::map<std::tuple<std::string, std::size_t, std::string>, Duplicates> repeats_;  // (method, first file, file)
  std::vector<std::size_t> duplicates_;
  std::vector<std::vector<GraspOutcome>> grasps_;  // [predictions file option][record]
  std::set<std::string> outside_;
  std::size_t ignored_ = 0;  // predictions of records outside the selection
};

// The prediction files' names, for the report.
std::vector<std::string> file_names(const EvalOptions& options);

// "%g" of a threshold, for messages and bootstrap stream names.
std::string format_tau(double tau);

}  // namespace imdial::eval::internal
