#include "imdial/eval/evaluate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

#include "imdial/eval/viz.h"
#include "imdial/formats/box.h"
#include "imdial/formats/imdial_io.h"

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

Error at(const Prediction& p, std::string field, std::string message) {
  Error e = make_error(std::move(message), std::move(field));
  e.file = p.file;
  e.line = p.line;
  return e;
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

EvalResult evaluate(const std::vector<Record>& records, const std::vector<Prediction>& predictions,
                    const EvalOptions& o, std::vector<Error> malformed) {
  EvalResult result;
  if (auto s = o.check(); !s) {
    result.errors.push_back(s.error());
    return result;
  }
  const std::vector<double>& th = o.thresholds;
  for (const Record& r : records)
    if (r.target < 0 || static_cast<std::size_t>(r.target) >= r.regions.size()) {
      result.errors.push_back(make_error("record '" + r.id + "' has no target region", "target"));
      return result;
    }
  // The id index is built only when a prediction is out of the dataset's order.
  std::unordered_map<std::string_view, std::size_t> by_id;
  auto lookup = [&](const std::string& id) -> std::optional<std::size_t> {
    if (by_id.empty()) {
      by_id.reserve(records.size() * 2);
      for (std::size_t i = 0; i < records.size(); ++i) by_id.emplace(records[i].id, i);
    }
    auto it = by_id.find(id);
    if (it == by_id.end()) return std::nullopt;
    return it->second;
  };

  Report report;
  report.dataset = o.dataset.string();
  for (const auto& f : o.predictions) report.files.push_back(f.string());
  report.records = static_cast<std::int64_t>(records.size());
  report.thresholds = th;
  report.bootstrap = o.bootstrap;
  report.seed = o.seed;
  report.efficiency = o.efficiency;

  // Methods in order of appearance; each prediction placed at (method, record).
  std::map<std::string, std::size_t> method_index;
  std::vector<std::vector<const Prediction*>> placed;  // [method][record]
  std::vector<Error> errors = std::move(malformed);
  const std::size_t n_malformed = errors.size();
  std::size_t next = 0;  // predictions usually follow the dataset's order: try the next record first
  for (const Prediction& p : predictions) {
    std::size_t record_index;
    if (next < records.size() && records[next].id == p.id) {
      record_index = next;
    } else {
      auto found = lookup(p.id);
      if (!found) {
        errors.push_back(at(p, "id", "'" + p.id + "' is not a record of the dataset"));
        continue;
      }
      record_index = *found;
    }
    next = record_index + 1 == records.size() ? 0 : record_index + 1;  // the next method starts over
    if (p.rounds.size() > kMaxRounds) {
      errors.push_back(at(p, "rounds", "at most " + std::to_string(kMaxRounds) + " rounds are supported (id '" + p.id + "')"));
      continue;
    }
    const std::string method = p.method.empty() ? o.method : p.method;
    if (method.empty()) {
      errors.push_back(at(p, "method", "no method name (id '" + p.id + "')"));
      continue;
    }
    auto [it, added] = method_index.emplace(method, report.methods.size());
    if (added) {
      report.methods.push_back(method);
      report.method_settings.emplace_back();
      placed.emplace_back(records.size(), nullptr);
    }
    const Prediction*& slot = placed[it->second][record_index];
    if (slot) {
      errors.push_back(at(p, "id", "second prediction for '" + p.id + "' of method '" + method + "' (first at " +
                                       slot->file + ":" + std::to_string(slot->line) + ")"));
      continue;
    }
    slot = &p;
    if (report.method_settings[it->second].empty()) report.method_settings[it->second] = p.settings_json;
  }
  for (const std::string& m : o.compare)
    if (!method_index.count(m)) errors.push_back(make_error("no predictions of method '" + m + "'", "--compare"));
  if (!errors.empty()) {
    // Only malformed lines (lenient mode) are tolerated; unknown ids and duplicates are always errors.
    if (!o.lenient || errors.size() > n_malformed) {
      result.errors = std::move(errors);
      return result;
    }
    for (const Error& e : errors) report.errors.push_back(e.str());
  }

  const std::size_t M = report.methods.size();
  // Score every (method, record) of the splits the method was run on.
  std::vector<std::array<bool, 6>> evaluated(M);
  std::vector<std::size_t> max_rounds(M, 0);
  for (std::size_t m = 0; m < M; ++m) {
    evaluated[m].fill(false);
    for (std::size_t r = 0; r < records.size(); ++r)
      if (placed[m][r]) {
        evaluated[m][static_cast<std::size_t>(records[r].split)] = true;
        max_rounds[m] = std::max(max_rounds[m], placed[m][r]->rounds.size());
      }
  }
  // Only the hit bits are kept per (method, record), for the paired comparisons; everything else
  // is summed on the fly.
  std::vector<std::vector<std::uint16_t>> hits(M, std::vector<std::uint16_t>(records.size(), 0));

  const bool by_split = has(o.by, "split"), by_category = has(o.by, "category");
  std::vector<std::string> categories;
  std::vector<std::size_t> category_index(records.size());
  if (by_category) {
    std::map<std::string, std::size_t> idx;
    for (const Record& r : records) idx.emplace(category_of(r), 0);
    for (auto& [name, i] : idx) {
      i = categories.size();
      categories.push_back(name);
    }
    for (std::size_t r = 0; r < records.size(); ++r) category_index[r] = idx[category_of(records[r])];
  }

  for (std::size_t m = 0; m < M; ++m) {
    const std::size_t T = max_rounds[m];
    Accumulator all;
    std::array<Accumulator, 6> per_split;
    std::vector<Accumulator> per_category(categories.size());
    for (std::size_t r = 0; r < records.size(); ++r) {
      const auto split = static_cast<std::size_t>(records[r].split);
      if (!evaluated[m][split]) continue;
      const Record& rec = records[r];
      Scored s;
      if (const Prediction* p = placed[m][r]) {
        s = score(rec.regions[static_cast<std::size_t>(rec.target)].box, *p, th, o.efficiency);
      } else {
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
        if (!evaluated[m][static_cast<std::size_t>(sp)]) continue;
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
    for (const Record& r : records) in_data[static_cast<std::size_t>(r.split)] = true;
    for (Split sp : kSplitOrder)
      if (in_data[static_cast<std::size_t>(sp)] && !evaluated[m][static_cast<std::size_t>(sp)])
        report.notes.push_back("method '" + report.methods[m] + "' has no predictions on split " +
                               std::string(to_string(sp)) + ": not evaluated there");
  }

  // Paired comparisons on the dialogues both methods were evaluated on.
  std::vector<std::string> pair = o.compare;
  if (pair.empty() && M == 2) pair = report.methods;
  if (pair.size() == 2) {
    const std::size_t a = method_index[pair[0]], b = method_index[pair[1]];
    auto compare_on = [&](std::optional<Split> only) {
      for (std::size_t i = 0; i < th.size(); ++i) {
        Comparison c;
        c.method_a = pair[0];
        c.method_b = pair[1];
        c.tau = th[i];
        if (only) c.split = std::string(to_string(*only));
        for (std::size_t r = 0; r < records.size(); ++r) {
          const auto sp = static_cast<std::size_t>(records[r].split);
          if (!evaluated[a][sp] || !evaluated[b][sp]) continue;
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
        if (evaluated[a][s] && evaluated[b][s]) compare_on(sp);
      }
  }
  result.report = std::move(report);
  return result;
}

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
  LoadedDataset data = read_imdial_file(o.dataset);
  if (!data.ok()) {
    result.errors = std::move(data.errors);
    return result;
  }
  std::vector<Prediction> predictions;
  std::vector<Error> malformed;
  for (std::size_t f = 0; f < o.predictions.size(); ++f) {
    const auto& file = o.predictions[f];
    LoadedPredictions loaded = read_predictions_file(file, o.method);
    if (!o.labels.empty())
      for (Prediction& p : loaded.predictions) p.method = o.labels[f];
    if (predictions.empty()) predictions = std::move(loaded.predictions);
    else std::move(loaded.predictions.begin(), loaded.predictions.end(), std::back_inserter(predictions));
    std::move(loaded.errors.begin(), loaded.errors.end(), std::back_inserter(malformed));
  }
  result = evaluate(data.records, predictions, o, std::move(malformed));
  if (result.report && !o.viz_dir.empty()) {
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
