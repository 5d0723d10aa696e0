#include "imdial/runtime/sweep.h"

#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include "imdial/eval/score.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/json.h"

namespace imdial::runtime {

Status SweepOptions::check() const {
  if (dataset.empty()) return make_error("a dataset is needed", "DATASET");
  if (modules.empty()) return make_error("--modules SPEC is needed", "--modules");
  if (output_dir.empty()) return make_error("-o DIR is needed", "-o");
  if (auto s = check_simulated_user(user, "a sweep"); !s) return s;
  if (lambdas.empty()) return make_error("no lambda values", "--lambda");
  for (double l : lambdas)
    if (!(l >= 0 && l <= 1)) return make_error("lambda values must be in [0, 1]", "--lambda");
  if (rounds.empty()) return make_error("no round counts", "--rounds");
  for (int t : rounds)
    if (t < 1) return make_error("round counts must be >= 1", "--rounds");
  if (jobs < 1) return make_error("--jobs must be >= 1", "--jobs");
  if (!(tau > 0 && tau <= 1)) return make_error("tau must be in (0, 1]", "--tau");
  return {};
}

Result<std::vector<double>> parse_grid(std::string_view text) {
  std::vector<double> out;
  auto number = [](std::string_view s, double& v) {
    std::string t(s);
    char* end = nullptr;
    v = std::strtod(t.c_str(), &end);
    return !t.empty() && end == t.c_str() + t.size();
  };
  if (text.find(':') != std::string_view::npos) {
    const auto a = text.find(':'), b = text.find(':', a + 1);
    double start = 0, stop = 0, step = 0;
    if (b == std::string_view::npos || !number(text.substr(0, a), start) || !number(text.substr(a + 1, b - a - 1), stop) ||
        !number(text.substr(b + 1), step) || !(step > 0) || stop < start)
      return make_error("expected START:STOP:STEP with STEP > 0, got '" + std::string(text) + "'", "--lambda");
    const int n = static_cast<int>(std::floor((stop - start) / step + 1e-9));
    for (int i = 0; i <= n; ++i) out.push_back(std::round((start + i * step) * 1e9) / 1e9);
    return out;
  }
  std::size_t p = 0;
  while (p <= text.size()) {
    const auto q = std::min(text.find(',', p), text.size());
    double v = 0;
    if (!number(text.substr(p, q - p), v)) return make_error("not a number list: '" + std::string(text) + "'", "--lambda");
    out.push_back(v);
    p = q + 1;
  }
  return out;
}

Result<std::vector<SweepRow>> sweep(const SweepOptions& o) {
  if (auto s = o.check(); !s) return s.error();
  auto data = read_imdial_file(o.dataset);
  if (!data.ok()) return data.errors.front();
  if (backend_reads_images(o.modules))
    for (const Record& r : data.records)
      if (auto s = check_image_file(o.dataset, r, o.roots); !s)
        return file_error(o.dataset.string(), s.error().message, s.error().field);
  std::error_code ec;
  std::filesystem::create_directories(o.output_dir, ec);
  if (ec) return make_error("cannot create " + o.output_dir.string() + ": " + ec.message());
  struct Point {
    double lambda;
    int rounds;
  };
  std::vector<Point> grid;
  for (int t : o.rounds)
    for (double l : o.lambdas) grid.push_back({l, t});
  std::vector<SweepRow> rows(grid.size());
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::optional<Error> failure;
  auto worker = [&] {
    auto backend = open_backend(o.modules, {.timeout_seconds = o.timeout_seconds});
    if (!backend) {
      std::lock_guard<std::mutex> lock(mu);
      if (!failure) failure = backend.error();
      return;
    }
    // check() admitted only simulated users: value() cannot throw.
    auto user = make_user({.name = o.user, .oracle = {.hint = o.oracle_hint, .seed = o.dialogue.seed}}).value();
    for (std::size_t i; (i = next++) < grid.size();) {
      {
        std::lock_guard<std::mutex> lock(mu);
        if (failure) break;
      }
      DialogueOptions d = o.dialogue;
      d.method = Method::kPrograsp;
      d.lambda = grid[i].lambda;
      d.rounds = grid[i].rounds;
      std::string lines;
      std::int64_t hits = 0, bound = 0, n = 0;
      std::optional<Error> err;
      for (const Record& r : data.records) {
        auto t = run_dialogue(r, make_scene(r, o.dataset, o.roots), **backend, user.get(), d);
        if (!t) {
          err = t.error();
          break;
        }
        lines += format_trace(*t, {{"modules", o.modules}, {"user", o.user}}) + "\n";
        if (!t->target) continue;
        ++n;
        const eval::HitRule rule = eval::HitRule::kReference;
        if (eval::accuracy_hit(t->box, *t->target, o.tau, rule, d.iou)) ++hits;
        if (!t->rounds.empty() && eval::upper_bound_hit(t->rounds.back().candidates, *t->target, o.tau, rule, d.iou))
          ++bound;
      }
      if (!err) {
        std::string name = "traces-T" + std::to_string(d.rounds) + "-lambda";
        append_json_number(name, d.lambda);
        if (auto s = write_file_atomically(o.output_dir / (name + ".jsonl"), lines); !s) err = s.error();
      }
      if (err) {
        std::lock_guard<std::mutex> lock(mu);
        if (!failure) failure = *err;
        break;
      }
      SweepRow& row = rows[i];
      row.lambda = d.lambda;
      row.rounds = d.rounds;
      row.hits = hits;
      row.n = n;
      row.accuracy = n ? static_cast<double>(hits) / static_cast<double>(n) : 0;
      row.upper_bound = n ? static_cast<double>(bound) / static_cast<double>(n) : 0;
    }
    (void)(*backend)->close();
  };
  std::vector<std::thread> threads;
  const int jobs = std::min<int>(o.jobs, static_cast<int>(grid.size()));
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) return *failure;
  SweepPlotOptions po;
  std::string tau;
  append_json_number(tau, o.tau);
  po.title = "Acc@" + tau + " vs lambda (" + o.dataset.filename().string() + ")";
  po.y_label = "Acc@" + tau + " (%)";
  if (auto s = write_sweep_outputs(rows, o.output_dir / "sweep.csv", o.output_dir / "sweep.png", po); !s)
    return s.error();
  return rows;
}

}  // namespace imdial::runtime
