#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "evaluator.h"
#include "imdial/formats/text.h"

namespace imdial::eval::internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::array<Split, 6> kSplitOrder = {Split::kVal, Split::kTestSeen, Split::kTestUnseen,
                                              Split::kTestCluttered, Split::kTrain, Split::kUnassigned};

// Per group sums, turned into a GroupRow at the end.
struct Accumulator {
  std::int64_t n = 0, missing = 0;
  std::array<std::int64_t, PredictionScore::kMaxThresholds> hits{};
  std::array<std::array<std::int64_t, PredictionScore::kMaxThresholds>, PredictionScore::kMaxRounds> upper{};
  std::array<std::int64_t, PredictionScore::kMaxRounds> interactions{};  // [k - 1]
  std::int64_t grasp_success = 0, graspable = 0, grasp_no_line = 0;

  // `grasp_hit`: the bit of kGraspTau in s.hits (only read when grasps are joined).
  void add(const PredictionScore& s, std::size_t n_th, std::size_t T, GraspOutcome grasp = GraspOutcome::kNoLine,
           std::uint16_t grasp_hit = 0) {
    ++n;
    if (!s.present) ++missing;
    if (s.present && grasp == GraspOutcome::kNoLine) ++grasp_no_line;
    if (grasp == GraspOutcome::kGraspable) {
      ++graspable;
      grasp_success += (s.hits & grasp_hit) != 0;
    }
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

GroupRow make_row(const Accumulator& a, GroupRow row, const std::vector<double>& th, std::size_t T,
                  const EvalOptions& o) {
  row.n = a.n;
  row.missing = a.missing;
  // Ambiguity groups add their name, so the other groups' streams stay as they were.
  const std::string base = row.method + "|" + row.split + "|" + row.category + "|" +
                           (row.ambiguity == "all" ? std::string() : row.ambiguity + "|");
  for (std::size_t i = 0; i < th.size(); ++i)
    row.acc.push_back(make_count(a.hits[i], a.n, o.bootstrap, o.seed, base + "acc|" + format_tau(th[i])));
  for (std::size_t t = 0; t < T; ++t) {
    std::vector<Count> per;
    for (std::size_t i = 0; i < th.size(); ++i)
      per.push_back(make_count(a.upper[t][i], a.n, o.bootstrap, o.seed,
                               base + "upper|" + std::to_string(t + 1) + "|" + format_tau(th[i])));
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
  if (!o.grasps.empty()) {
    GraspSuccess g;
    g.success = make_count(a.grasp_success, a.n, o.bootstrap, o.seed, base + "grasp");
    g.graspable = a.graspable;
    g.no_line = a.grasp_no_line;
    row.grasp = g;
  }
  return row;
}

bool has(const std::vector<std::string>& v, std::string_view s) { return std::find(v.begin(), v.end(), s) != v.end(); }

std::string category_of(const Record& r) {
  const std::string& c = r.regions[static_cast<std::size_t>(r.target)].category;
  return c.empty() ? "(unknown)" : c;
}


}  // namespace

std::string format_tau(double tau) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", tau);
  return buf;
}

Target target_of(const Record& r) {
  return {r.id, r.split, r.regions[static_cast<std::size_t>(r.target)].box, category_of(r), r.candidates.size()};
}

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
  report.iou = o.iou;
  report.methods = methods_;
  report.method_settings = method_settings_;

  for (const auto& [key, d] : repeats_) {
    const auto& [method, first_file, file] = key;
    if (d.count < 2 && files_[first_file] == file) continue;  // one repeated id in a file: a slip, not two runs
    std::string& m = errors_[d.error_index].message;
    if (files_[first_file] == file) {
      m += "; " + plural(d.count, "id") + " of method '" + method + "' twice in this file: one run per file";
    } else {
      m += "; " + plural(d.count, "id") + " of method '" + method + "' in both " + files_[first_file] + " and this file";
    }
    m += " (name the runs apart: imdial run --label NAME, or imdial eval --labels A,B)";
  }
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

  const bool by_split = has(o.by, "split"), by_category = has(o.by, "category"), by_ambiguity = has(o.by, "ambiguity");
  // The grasps file of each placed prediction's file (files_ are in placement order).
  std::vector<const std::vector<GraspOutcome>*> grasps_of_file(files_.size(), nullptr);
  for (std::size_t f = 0; f < files_.size(); ++f)
    for (std::size_t g = 0; g < grasps_.size() && g < o.predictions.size(); ++g)
      if (o.predictions[g].string() == files_[f]) grasps_of_file[f] = &grasps_[g];
  const auto grasp_tau = std::find(th.begin(), th.end(), kGraspTau);
  const std::uint16_t grasp_hit =
      grasp_tau == th.end() ? 0 : static_cast<std::uint16_t>(1u << static_cast<std::size_t>(grasp_tau - th.begin()));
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
    std::array<Accumulator, 2> per_ambiguity;  // [0] ambiguous, [1] non-ambiguous
    for (std::size_t r = 0; r < records.size(); ++r) {
      const auto split = static_cast<std::size_t>(records[r].split);
      if (!evaluated_[m][split]) continue;
      const Target& rec = records[r];
      PredictionScore s = placed_[m][r].scored;
      if (!s.present) {
        s.interactions = static_cast<std::uint8_t>(T);  // never succeeded: T
        report.missing.push_back({report.methods[m], rec.id, std::string(to_string(rec.split)), "no valid prediction"});
      }
      hits[m][r] = s.hits;
      GraspOutcome grasp = GraspOutcome::kNoLine;
      if (s.present && grasps_of_file[placed_[m][r].file]) grasp = (*grasps_of_file[placed_[m][r].file])[r];
      all.add(s, th.size(), T, grasp, grasp_hit);
      if (by_split) per_split[split].add(s, th.size(), T, grasp, grasp_hit);
      if (by_category) per_category[category_index[r]].add(s, th.size(), T, grasp, grasp_hit);
      if (by_ambiguity) per_ambiguity[rec.initial_candidates >= 2 ? 0 : 1].add(s, th.size(), T, grasp, grasp_hit);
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
    if (by_ambiguity)
      for (std::size_t a = 0; a < per_ambiguity.size(); ++a) {
        GroupRow row = base;
        row.dimension = "ambiguity";
        row.ambiguity = std::string(a == 0 ? kAmbiguous : kNonAmbiguous);
        report.rows.push_back(make_row(per_ambiguity[a], row, th, T, o));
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
                                         stream_seed(o.seed, pair[0] + "|" + pair[1] + "|" + c.split + "|" + format_tau(c.tau)));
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
  if (o.selected) {
    report.notes.push_back("--where/--ids: " + std::to_string(records.size()) + " records selected; " +
                           std::to_string(ignored_) + " predictions of records outside the selection ignored");
  }
  result.report = std::move(report);
  return result;
}

std::vector<std::string> file_names(const EvalOptions& o) {
  std::vector<std::string> out;
  for (const auto& f : o.predictions) out.push_back(f.string());
  return out;
}

}  // namespace imdial::eval::internal
