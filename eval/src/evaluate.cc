#include "imdial/eval/evaluate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "imdial/eval/viz.h"
#include "imdial/formats/box.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/limits.h"
#include "imdial/formats/line_blocks.h"

namespace imdial::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMaxThresholds = 16;
constexpr std::size_t kMaxRounds = 16;
constexpr std::array<Split, 6> kSplitOrder = {Split::kVal, Split::kTestSeen, Split::kTestUnseen,
                                              Split::kTestCluttered, Split::kTrain, Split::kUnassigned};

// One (method, dialogue), scored.
struct Scored {
  bool present = false;
  std::uint16_t hits = 0;           // bit i: hit at thresholds[i]
  std::uint8_t interactions = 0;    // 1..T; 0 = no rounds
  std::uint8_t rounds = 0;          // rounds in the prediction
  std::array<std::uint16_t, kMaxRounds> upper{};  // [t - 1]: bit i = a candidate hits at thresholds[i]
};

Scored score(const Box& target, const Prediction& p, const std::vector<double>& th, EfficiencyRule rule) {
  Scored s;
  s.present = true;
  if (p.box)
    for (std::size_t i = 0; i < th.size(); ++i)
      if (is_hit(*p.box, target, th[i])) s.hits |= static_cast<std::uint16_t>(1u << i);
  const std::size_t T = p.rounds.size();
  s.rounds = static_cast<std::uint8_t>(T);
  if (T == 0) return s;
  s.interactions = static_cast<std::uint8_t>(T);
  for (std::size_t k = 0; k < T; ++k) {
    const auto& b = p.rounds[k].box;
    if (!b) continue;
    const bool ended = rule == EfficiencyRule::kPaper ? iou(*b, target) > 0.5 : is_hit(*b, target, 0.5);
    if (ended) {
      s.interactions = static_cast<std::uint8_t>(k + 1);
      break;
    }
  }
  for (std::size_t t = 0; t < T; ++t) {
    std::uint16_t mask = 0;
    for (const Box& c : p.rounds[t].candidates)
      for (std::size_t i = 0; i < th.size(); ++i)
        if (is_hit(c, target, th[i])) mask |= static_cast<std::uint16_t>(1u << i);
    s.upper[t] = mask;
  }
  return s;
}

// Per group sums, turned into a GroupRow at the end.
struct Accumulator {
  std::int64_t n = 0, missing = 0;
  std::array<std::int64_t, kMaxThresholds> hits{};
  std::array<std::array<std::int64_t, kMaxThresholds>, kMaxRounds> upper{};
  std::array<std::int64_t, kMaxRounds> interactions{};  // [k - 1]

  void add(const Scored& s, std::size_t n_th, std::size_t T) {
    ++n;
    if (!s.present) ++missing;
    for (std::size_t i = 0; i < n_th; ++i) hits[i] += (s.hits >> i) & 1u;
    for (std::size_t t = 0; t < T; ++t) {
      const std::uint16_t m = s.rounds == 0 ? 0 : s.upper[std::min<std::size_t>(t, s.rounds - 1)];
      for (std::size_t i = 0; i < n_th; ++i) upper[t][i] += (m >> i) & 1u;
    }
    if (s.interactions > 0) ++interactions[s.interactions - 1];
  }
};

Count make_count(std::int64_t k, std::int64_t n, int bootstrap, std::uint64_t seed, const std::string& name) {
  Count c;
  c.k = k;
  c.n = n;
  c.wilson = wilson_interval(k, n);
  if (bootstrap > 0) c.bootstrap = bootstrap_proportion(k, n, bootstrap, stream_seed(seed, name)).interval;
  return c;
}

std::string fmt_tau(double tau) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", tau);
  return buf;
}

GroupRow make_row(const Accumulator& a, GroupRow row, const std::vector<double>& th, std::size_t T,
                  const EvalOptions& o) {
  row.n = a.n;
  row.missing = a.missing;
  const std::string base = row.method + "|" + row.split + "|" + row.category + "|";
  for (std::size_t i = 0; i < th.size(); ++i)
    row.acc.push_back(make_count(a.hits[i], a.n, o.bootstrap, o.seed, base + "acc|" + fmt_tau(th[i])));
  for (std::size_t t = 0; t < T; ++t) {
    std::vector<Count> per;
    for (std::size_t i = 0; i < th.size(); ++i)
      per.push_back(make_count(a.upper[t][i], a.n, o.bootstrap, o.seed,
                               base + "upper|" + std::to_string(t + 1) + "|" + fmt_tau(th[i])));
    row.upper.push_back(std::move(per));
  }
  if (T > 0) {
    Efficiency e;
    std::vector<double> values;
    double sum = 0, sum2 = 0;
    for (std::size_t k = 0; k < T; ++k) {
      e.histogram.push_back(a.interactions[k]);
      values.push_back(static_cast<double>(k + 1));
      e.n += a.interactions[k];
      sum += static_cast<double>(k + 1) * static_cast<double>(a.interactions[k]);
      sum2 += static_cast<double>((k + 1) * (k + 1)) * static_cast<double>(a.interactions[k]);
    }
    if (e.n > 0) {
      const double n = static_cast<double>(e.n);
      e.mean = sum / n;
      const double var = e.n > 1 ? std::max(0.0, (sum2 - n * e.mean * e.mean) / (n - 1)) : 0.0;
      const double half = kZ95 * std::sqrt(var / n);
      e.normal = {e.mean - half, e.mean + half};
      if (o.bootstrap > 0)
        e.bootstrap = bootstrap_mean(values, e.histogram, o.bootstrap, stream_seed(o.seed, base + "interactions")).interval;
    } else {
      e.mean = kNaN;
      e.normal = {kNaN, kNaN};
    }
    row.efficiency = std::move(e);
  }
  return row;
}

bool has(const std::vector<std::string>& v, std::string_view s) { return std::find(v.begin(), v.end(), s) != v.end(); }

std::string category_of(const Record& r) {
  const std::string& c = r.regions[static_cast<std::size_t>(r.target)].category;
  return c.empty() ? "(unknown)" : c;
}


}  // namespace

Result<ReportFormat> parse_report_format(std::string_view text) {
  if (text == "text") return ReportFormat::kText;
  if (text == "md" || text == "markdown") return ReportFormat::kMarkdown;
  if (text == "csv") return ReportFormat::kCsv;
  if (text == "json") return ReportFormat::kJson;
  if (text == "latex" || text == "tex") return ReportFormat::kLatex;
  return make_error("unknown report format '" + std::string(text) + "' (text, md, csv, json, latex)", "--format");
}

Status EvalOptions::check() const {
  if (thresholds.empty()) return make_error("at least one threshold is needed", "--thresholds");
  if (thresholds.size() > kMaxThresholds)
    return make_error("at most " + std::to_string(kMaxThresholds) + " thresholds", "--thresholds");
  for (double t : thresholds)
    if (!(t > 0 && t <= 1)) return make_error("threshold " + fmt_tau(t) + " is not in (0, 1]", "--thresholds");
  for (const std::string& b : by)
    if (b != "split" && b != "category" && b != "method")
      return make_error("unknown breakdown '" + b + "' (split, category, method)", "--by");
  if (bootstrap < 0) return make_error("must not be negative", "--bootstrap");
  if (!compare.empty() && (compare.size() != 2 || compare[0] == compare[1]))
    return make_error("needs two different method names A,B", "--compare");
  if (!(viz_tau > 0 && viz_tau <= 1)) return make_error("must be in (0, 1]", "--viz-tau");
  if (!labels.empty() && labels.size() != predictions.size())
    return make_error(std::to_string(labels.size()) + " labels for " + std::to_string(predictions.size()) +
                          " predictions files (one each)",
                      "--labels");
  for (const std::string& l : labels)
    if (l.empty()) return make_error("a label must not be empty", "--labels");
  return {};
}

double Count::rate() const { return n > 0 ? static_cast<double>(k) / static_cast<double>(n) : kNaN; }

const GroupRow* Report::find(std::string_view method, std::string_view split, std::string_view category) const {
  for (const GroupRow& r : rows)
    if (r.method == method && r.split == split && r.category == category) return &r;
  return nullptr;
}

ExitCode report_exit_code(const Report& report) {
  return report.missing.empty() && report.errors.empty() ? ExitCode::kOk : ExitCode::kFindings;
}

namespace {

// What the evaluator keeps of a record: run_eval reads the dataset into these, not into Records.
struct Target {
  std::string id;
  Split split = Split::kUnassigned;
  Box box;
  std::string category;  // category_of()
};

Target target_of(const Record& r) {
  return {r.id, r.split, r.regions[static_cast<std::size_t>(r.target)].box, category_of(r)};
}

// Record index by id: open addressing over (hash, index) pairs in one array. Half a million
// records index in a few ms, where a node-based unordered_map spent 150 ms allocating nodes.
class IdIndex {
 public:
  // Indexes ids[0, n); an id seen before is not indexed, and its position goes to `duplicates`.
  template <class Ids>
  void build(const Ids& ids, std::size_t n, std::vector<std::size_t>& duplicates) {
    std::size_t cap = 16;
    while (cap < 2 * n) cap *= 2;
    slots_.assign(cap, Slot{});
    mask_ = cap - 1;
    for (std::size_t i = 0; i < n; ++i) {
      const std::string_view id = ids(i);
      const std::uint64_t h = hash(id);
      std::size_t k = h & mask_;
      bool duplicate = false;
      for (; slots_[k].index != kEmpty; k = (k + 1) & mask_)
        if (slots_[k].hash == h && ids(slots_[k].index) == id) {
          duplicate = true;
          break;
        }
      if (duplicate) duplicates.push_back(i);
      else slots_[k] = {h, static_cast<std::uint32_t>(i)};
    }
  }
  template <class Ids>
  std::optional<std::size_t> find(const Ids& ids, std::string_view id) const {
    if (slots_.empty()) return std::nullopt;
    const std::uint64_t h = hash(id);
    for (std::size_t k = h & mask_; slots_[k].index != kEmpty; k = (k + 1) & mask_)
      if (slots_[k].hash == h && ids(slots_[k].index) == id) return slots_[k].index;
    return std::nullopt;
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
  struct Slot {
    std::uint64_t hash = 0;
    std::uint32_t index = kEmpty;
  };
  static std::uint64_t hash(std::string_view s) { return std::hash<std::string_view>{}(s); }
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

// A parsed prediction scored against its record; built on any thread, placed in input order.
struct Prepared {
  std::optional<std::size_t> record;  // nullopt: the id is not in the dataset
  std::string id, method, settings_json;
  std::size_t rounds = 0;
  Scored scored;
  std::int64_t line = 0;
};

// A placed prediction: its score and where it came from (for "second prediction" messages).
struct Slot {
  Scored scored;  // scored.present: a prediction was placed here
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
      if (p.rounds.size() <= kMaxRounds) out.scored = score(targets_[*out.record].box, p, o_.thresholds, o_.efficiency);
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
    if (!p.record) return at("id", "'" + p.id + "' is not a record of the dataset");
    if (p.rounds > kMaxRounds)
      return at("rounds", "at most " + std::to_string(kMaxRounds) + " rounds are supported (id '" + p.id + "')");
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
    if (slot.scored.present)
      return at("id", "second prediction for '" + p.id + "' of method '" + p.method + "' (first at " +
                          files_[slot.file] + ":" + std::to_string(slot.line) + ")");
    slot.scored = p.scored;
    slot.file = file_index(file);
    slot.line = p.line;
    max_rounds_[m] = std::max(max_rounds_[m], p.rounds);
    evaluated_[m][static_cast<std::size_t>(targets_[*p.record].split)] = true;
    if (method_settings_[m].empty()) method_settings_[m] = std::move(p.settings_json);
  }

  void add_malformed(Error e) { malformed_.push_back(std::move(e)); }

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
  std::vector<std::size_t> duplicates_;
};

EvalResult Evaluator::finish(std::vector<std::string> files) {
  EvalResult result;
  const EvalOptions& o = o_;
  const std::vector<double>& th = o.thresholds;
  const std::vector<Target>& records = targets_;
  Report report;
  report.dataset = o.dataset.string();
  report.files = std::move(files);
  report.records = static_cast<std::int64_t>(records.size());
  report.thresholds = th;
  report.bootstrap = o.bootstrap;
  report.seed = o.seed;
  report.efficiency = o.efficiency;
  report.methods = methods_;
  report.method_settings = method_settings_;

  std::vector<Error> errors = std::move(malformed_);
  const std::size_t n_malformed = errors.size();
  std::move(errors_.begin(), errors_.end(), std::back_inserter(errors));
  for (const std::string& m : o.compare)
    if (!method_index_.count(m)) errors.push_back(make_error("no predictions of method '" + m + "'", "--compare"));
  if (!errors.empty()) {
    // Only malformed lines (lenient mode) are tolerated; unknown ids and duplicates are always errors.
    if (!o.lenient || errors.size() > n_malformed) {
      result.errors = std::move(errors);
      return result;
    }
    for (const Error& e : errors) report.errors.push_back(e.str());
  }

  const std::size_t M = report.methods.size();
  // Only the hit bits are kept per (method, record), for the paired comparisons; everything else
  // is summed on the fly.
  std::vector<std::vector<std::uint16_t>> hits(M, std::vector<std::uint16_t>(records.size(), 0));

  const bool by_split = has(o.by, "split"), by_category = has(o.by, "category");
  std::vector<std::string> categories;
  std::vector<std::size_t> category_index(records.size());
  if (by_category) {
    std::map<std::string, std::size_t> idx;
    for (const Target& r : records) idx.emplace(r.category, 0);
    for (auto& [name, i] : idx) {
      i = categories.size();
      categories.push_back(name);
    }
    for (std::size_t r = 0; r < records.size(); ++r) category_index[r] = idx[records[r].category];
  }

  for (std::size_t m = 0; m < M; ++m) {
    const std::size_t T = max_rounds_[m];
    Accumulator all;
    std::array<Accumulator, 6> per_split;
    std::vector<Accumulator> per_category(categories.size());
    for (std::size_t r = 0; r < records.size(); ++r) {
      const auto split = static_cast<std::size_t>(records[r].split);
      if (!evaluated_[m][split]) continue;
      const Target& rec = records[r];
      Scored s = placed_[m][r].scored;
      if (!s.present) {
        s.interactions = static_cast<std::uint8_t>(T);  // never succeeded: T
        report.missing.push_back({report.methods[m], rec.id, std::string(to_string(rec.split)), "no valid prediction"});
      }
      hits[m][r] = s.hits;
      all.add(s, th.size(), T);
      if (by_split) per_split[split].add(s, th.size(), T);
      if (by_category) per_category[category_index[r]].add(s, th.size(), T);
    }
    GroupRow base;
    base.method = report.methods[m];
    report.rows.push_back(make_row(all, base, th, T, o));
    if (by_split)
      for (Split sp : kSplitOrder) {
        if (!evaluated_[m][static_cast<std::size_t>(sp)]) continue;
        GroupRow row = base;
        row.dimension = "split";
        row.split = std::string(to_string(sp));
        report.rows.push_back(make_row(per_split[static_cast<std::size_t>(sp)], row, th, T, o));
      }
    if (by_category)
      for (std::size_t c = 0; c < categories.size(); ++c) {
        if (per_category[c].n == 0) continue;
        GroupRow row = base;
        row.dimension = "category";
        row.category = categories[c];
        report.rows.push_back(make_row(per_category[c], row, th, T, o));
      }
    std::array<bool, 6> in_data{};
    for (const Target& r : records) in_data[static_cast<std::size_t>(r.split)] = true;
    for (Split sp : kSplitOrder)
      if (in_data[static_cast<std::size_t>(sp)] && !evaluated_[m][static_cast<std::size_t>(sp)])
        report.notes.push_back("method '" + report.methods[m] + "' has no predictions on split " +
                               std::string(to_string(sp)) + ": not evaluated there");
  }

  // Paired comparisons on the dialogues both methods were evaluated on.
  std::vector<std::string> pair = o.compare;
  if (pair.empty() && M == 2) pair = report.methods;
  if (pair.size() == 2) {
    const std::size_t a = method_index_[pair[0]], b = method_index_[pair[1]];
    auto compare_on = [&](std::optional<Split> only) {
      for (std::size_t i = 0; i < th.size(); ++i) {
        Comparison c;
        c.method_a = pair[0];
        c.method_b = pair[1];
        c.tau = th[i];
        if (only) c.split = std::string(to_string(*only));
        for (std::size_t r = 0; r < records.size(); ++r) {
          const auto sp = static_cast<std::size_t>(records[r].split);
          if (!evaluated_[a][sp] || !evaluated_[b][sp]) continue;
          if (only && records[r].split != *only) continue;
          const bool ha = (hits[a][r] >> i) & 1u, hb = (hits[b][r] >> i) & 1u;
          ++c.n;
          c.a_hits += ha;
          c.b_hits += hb;
          c.a_only += ha && !hb;
          c.b_only += hb && !ha;
        }
        if (c.n == 0) continue;
        c.difference = static_cast<double>(c.a_hits - c.b_hits) / static_cast<double>(c.n);
        c.mcnemar_p = mcnemar_exact_p(c.a_only, c.b_only);
        if (o.bootstrap > 0)
          c.bootstrap = paired_bootstrap(c.a_only, c.b_only, c.n, o.bootstrap,
                                         stream_seed(o.seed, pair[0] + "|" + pair[1] + "|" + c.split + "|" + fmt_tau(c.tau)));
        report.comparisons.push_back(c);
      }
    };
    compare_on(std::nullopt);
    if (by_split)
      for (Split sp : kSplitOrder) {
        const auto s = static_cast<std::size_t>(sp);
        if (evaluated_[a][s] && evaluated_[b][s]) compare_on(sp);
      }
  }
  result.report = std::move(report);
  return result;
}

std::vector<std::string> file_names(const EvalOptions& o) {
  std::vector<std::string> out;
  for (const auto& f : o.predictions) out.push_back(f.string());
  return out;
}

}  // namespace

EvalResult evaluate(const std::vector<Record>& records, const std::vector<Prediction>& predictions,
                    const EvalOptions& o, std::vector<Error> malformed) {
  EvalResult result;
  if (auto s = o.check(); !s) {
    result.errors.push_back(s.error());
    return result;
  }
  std::vector<Target> targets;
  targets.reserve(records.size());
  for (const Record& r : records) {
    if (r.target < 0 || static_cast<std::size_t>(r.target) >= r.regions.size()) {
      result.errors.push_back(make_error("record '" + r.id + "' has no target region", "target"));
      return result;
    }
    targets.push_back(target_of(r));
  }
  Evaluator ev(std::move(targets), o);
  for (Error& e : malformed) ev.add_malformed(std::move(e));
  std::size_t hint = 0;
  for (const Prediction& p : predictions) ev.place(ev.prepare(p, hint), p.file);
  return ev.finish(file_names(o));
}

namespace {

// The dataset as evaluation targets, parsed on several threads, with the checks and messages of
// read_imdial in line order; `lines[i]` is the line of target i. Duplicate ids are found by the
// Evaluator's index (run_eval reports them).
std::vector<Target> read_targets(const std::filesystem::path& path, std::vector<std::int64_t>& lines,
                                 std::vector<Error>& errors) {
  const std::string name = path.string();
  struct Parsed {
    std::vector<std::pair<std::int64_t, Target>> targets;
    std::vector<Error> errors;
    std::size_t bytes = 0;  // of the block's text
  };
  std::vector<Target> targets;
  const Status read = for_each_line_block_in_file(
      path, "file",
      [&](const LineBlock& block) {
        Parsed out;
        out.bytes = block.text.size() + block.lines.size();
        out.targets.reserve(block.lines.size());
        for (const LineBlock::Line& l : block.lines) {
          auto rec = parse_imdial_line(block.view(l), l.overlong, ReadOptions{}, name, l.number);
          if (!rec) continue;  // blank
          if (!*rec) out.errors.push_back(std::move(rec->error()));
          else out.targets.emplace_back(l.number, target_of(**rec));
        }
        return out;
      },
      [&](Parsed&& block) {
        if (targets.empty() && !block.targets.empty()) {
          // Reserve from the first block's density: growing a vector of half a million targets
          // by doubling costs more (copies, page faults) than parsing them.
          std::error_code ec;
          const auto bytes = std::filesystem::file_size(path, ec);
          if (!ec && block.bytes > 0) {
            const double estimate = static_cast<double>(bytes) / static_cast<double>(block.bytes) *
                                    static_cast<double>(block.targets.size()) * 1.05 + 16;
            targets.reserve(static_cast<std::size_t>(std::min(estimate, 1e8)));
            lines.reserve(targets.capacity());
          }
        }
        // Errors and records of one block are merged by line, so messages stay in file order.
        auto e = block.errors.begin();
        for (auto& [line, t] : block.targets) {
          for (; e != block.errors.end() && e->line < line; ++e) errors.push_back(std::move(*e));
          targets.push_back(std::move(t));
          lines.push_back(line);
        }
        for (; e != block.errors.end(); ++e) errors.push_back(std::move(*e));
      });
  if (!read) errors.push_back(read.error());  // cannot open it, or a read error
  return targets;
}

// One predictions file into the evaluator, parsed and scored on several threads, placed in order.
// `label`, when not empty, replaces every line's method; `default_method` fills lines without one.
void add_predictions_file(Evaluator& ev, const std::filesystem::path& path, const std::string& label,
                          const std::string& default_method) {
  const std::string name = path.string();
  struct Parsed {
    std::vector<Prepared> prepared;
    std::vector<Error> malformed;
  };
  const Status read = for_each_line_block_in_file(
      path, "predictions file",
      [&](const LineBlock& block) {
        Parsed out;
        out.prepared.reserve(block.lines.size());
        std::size_t hint = 0;
        for (const LineBlock::Line& l : block.lines) {
          // No file name per prediction (it would be a copy per line): errors get it here.
          auto p = parse_prediction_line(block.view(l), l.overlong, {}, l.number);
          if (!p) continue;  // blank
          if (!*p) {
            Error e = std::move(p->error());
            e.file = name;
            out.malformed.push_back(std::move(e));
            continue;
          }
          Prediction& pred = p->value();
          if (!label.empty()) pred.method = label;
          else if (pred.method.empty()) pred.method = default_method;
          out.prepared.push_back(ev.prepare(pred, hint));
        }
        return out;
      },
      [&](Parsed&& block) {
        for (Error& e : block.malformed) ev.add_malformed(std::move(e));
        for (Prepared& p : block.prepared) ev.place(std::move(p), name);
      });
  if (!read) ev.add_malformed(read.error());
}

}  // namespace

EvalResult run_eval(const EvalOptions& o) {
  EvalResult result;
  if (auto s = o.check(); !s) {
    result.errors.push_back(s.error());
    return result;
  }
  if (o.predictions.empty()) {
    result.errors.push_back(make_error("no predictions files given", "PREDICTIONS"));
    return result;
  }
  std::vector<Error> dataset_errors;
  std::vector<std::int64_t> lines;
  Evaluator ev(read_targets(o.dataset, lines, dataset_errors), o);
  for (std::size_t i : ev.duplicate_ids()) {
    Error d = make_error("duplicate record id '" + ev.id(i) + "'", "id");
    d.file = o.dataset.string();
    d.line = lines[i];
    dataset_errors.push_back(std::move(d));
  }
  if (!dataset_errors.empty()) {
    // The same messages, in line order, as read_imdial gives.
    std::stable_sort(dataset_errors.begin(), dataset_errors.end(),
                     [](const Error& a, const Error& b) { return a.line < b.line; });
    result.errors = std::move(dataset_errors);
    return result;
  }
  for (std::size_t f = 0; f < o.predictions.size(); ++f) {
    const auto& file = o.predictions[f];
    // Lines without a method take --method or the file name (read_predictions_file's rule).
    add_predictions_file(ev, file, o.labels.empty() ? std::string() : o.labels[f],
                         o.method.empty() ? method_from_path(file) : o.method);
  }
  result = ev.finish(file_names(o));
  if (result.report && !o.viz_dir.empty()) {
    // The viz draws whole dialogues, so it reads the files again in full (viz sets are small).
    LoadedDataset data = read_imdial_file(o.dataset);
    std::vector<Prediction> predictions;
    for (std::size_t f = 0; f < o.predictions.size(); ++f) {
      LoadedPredictions loaded = read_predictions_file(o.predictions[f], o.method);
      for (Prediction& p : loaded.predictions) {
        if (!o.labels.empty()) p.method = o.labels[f];
        predictions.push_back(std::move(p));
      }
    }
    VizOptions v;
    v.dir = o.viz_dir;
    v.dataset_file = o.dataset;
    v.tau = o.viz_tau;
    auto viz = write_viz(data.records, predictions, *result.report, v);
    if (!viz) {
      result.errors.push_back(viz.error());
      result.report.reset();
    }
  }
  return result;
}

}  // namespace imdial::eval
