// bench_eval: evaluates N dialogues x M methods (default 500,000 x 2 = 1,000,000 predictions, two
// rounds each) with B bootstrap resamples (default 1,000), timing imdial::eval::evaluate in memory.
// It also writes the same data as raw arrays (DIR/arrays.bin) for bench/eval/numpy_eval.py, and with
// --files the dataset and prediction files for timing `imdial eval` end to end.
// Usage: bench_eval DIR [--n N] [--methods M] [--bootstrap B] [--files]
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "imdial/eval/evaluate.h"
#include "imdial/eval/predictions.h"
#include "imdial/formats/imdial_io.h"

using namespace imdial;
using namespace imdial::eval;

namespace {

Box random_box(Rng& rng) {
  const double x = rng.uniform() * 540, y = rng.uniform() * 380;
  return {std::floor(x), std::floor(y), std::floor(x + 20 + rng.uniform() * 80), std::floor(y + 20 + rng.uniform() * 80)};
}

Box jitter(Rng& rng, const Box& b, double px) {
  auto j = [&] { return std::floor((rng.uniform() * 2 - 1) * px); };
  return {b.x1 + j(), b.y1 + j(), b.x2 + j(), b.y2 + j()};
}

void put(std::vector<double>& v, const Box& b) { v.insert(v.end(), {b.x1, b.y1, b.x2, b.y2}); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_eval DIR [--n N] [--methods M] [--bootstrap B] [--repeat R] [--files]\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  long n = 500000;
  int methods = 2, bootstrap = 1000, repeat = 3;
  bool files = false;
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--n") && i + 1 < argc) n = std::atol(argv[++i]);
    else if (!std::strcmp(argv[i], "--methods") && i + 1 < argc) methods = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--bootstrap") && i + 1 < argc) bootstrap = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--files")) files = true;
  }
  std::filesystem::create_directories(dir);
  const Split splits[] = {Split::kVal, Split::kTestSeen, Split::kTestUnseen, Split::kTestCluttered, Split::kTrain};

  Rng rng(2024);
  std::vector<Record> records(static_cast<std::size_t>(n));
  std::vector<double> targets;
  std::vector<std::int8_t> split_codes;
  for (long i = 0; i < n; ++i) {
    Record& r = records[static_cast<std::size_t>(i)];
    r.id = "d" + std::to_string(i);
    r.split = splits[i % 5];
    r.image = {"images/scene.png", 640, 480, ""};
    r.regions.push_back({random_box(rng), "c" + std::to_string(i % 86), std::nullopt});
    r.candidates = {0};
    r.target = 0;
    put(targets, r.regions[0].box);
    split_codes.push_back(static_cast<std::int8_t>(i % 5));
  }
  std::vector<Prediction> preds;
  preds.reserve(static_cast<std::size_t>(n) * methods);
  std::vector<double> finals, round_boxes, round_cands;
  for (int m = 0; m < methods; ++m) {
    const double skill = 0.6 + 0.1 * m;
    for (long i = 0; i < n; ++i) {
      const Box& t = records[static_cast<std::size_t>(i)].regions[0].box;
      Prediction p;
      p.id = records[static_cast<std::size_t>(i)].id;
      p.method = "method" + std::to_string(m);
      const Box final_box = rng.uniform() < skill ? jitter(rng, t, 8) : random_box(rng);
      const Box first = rng.uniform() < 0.5 ? final_box : random_box(rng);
      const Box other = random_box(rng);
      p.box = final_box;
      p.rounds.push_back({first, {other, first}, "", ""});
      p.rounds.push_back({final_box, {other, final_box}, "", ""});
      put(finals, final_box);
      put(round_boxes, first);
      put(round_boxes, final_box);
      for (const Box& b : {other, first, other, final_box}) put(round_cands, b);
      preds.push_back(std::move(p));
    }
  }

  // Raw arrays for numpy: header (n, methods, T=2, C=2) then float64 targets (n,4), finals (m,n,4),
  // round boxes (m,n,2,4), candidates (m,n,2,2,4), then int8 split codes (n).
  {
    std::ofstream out(dir / "arrays.bin", std::ios::binary);
    const std::int64_t header[4] = {n, methods, 2, 2};
    out.write(reinterpret_cast<const char*>(header), sizeof header);
    for (const auto* v : {&targets, &finals, &round_boxes, &round_cands})
      out.write(reinterpret_cast<const char*>(v->data()), static_cast<std::streamsize>(v->size() * sizeof(double)));
    out.write(reinterpret_cast<const char*>(split_codes.data()), static_cast<std::streamsize>(split_codes.size()));
  }
  if (files) {
    if (auto s = write_imdial_file(dir / "bench.imdial.jsonl", records); !s) {
      std::fprintf(stderr, "%s\n", s.error().str().c_str());
      return 2;
    }
    std::ofstream out(dir / "bench.predictions.jsonl", std::ios::binary);
    for (const Prediction& p : preds) out << format_prediction(p) << '\n';
  }

  EvalOptions o;
  o.thresholds = {0.5, 0.9};
  o.by = {"split"};
  o.bootstrap = bootstrap;
  o.seed = 7;
  // Wall time and process CPU time of each of `repeat` evaluations (numpy_eval.py --repeat times
  // the same way): the median is the figure, the best is printed beside it.
  std::vector<double> walls, cpus;
  EvalResult result;
  for (int rep = 0; rep < repeat; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    result = evaluate(records, preds, o);
    walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpus.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
  };
  const double med = median(walls), med_cpu = median(cpus), best = *std::min_element(walls.begin(), walls.end());
  if (!result.report) {
    std::fprintf(stderr, "%s\n", result.errors[0].str().c_str());
    return 1;
  }
  const Report& rep = *result.report;
  // A few numbers to compare with numpy (which must agree exactly on the counts).
  std::printf("{\"impl\":\"imdial (C++)\",\"allocator\":\"" IMDIAL_ALLOCATOR_NAME "\",\"predictions\":%zu,\"bootstrap\":%d,\"repeat\":%d,\"seconds\":%.4f,\"best_seconds\":%.4f,"
              "\"cpu_seconds\":%.4f", preds.size(), bootstrap, repeat, med, best, med_cpu);
  for (const std::string& m : rep.methods) {
    const GroupRow* g = rep.find(m);
    std::printf(",\"%s\":{\"acc05\":%lld,\"acc09\":%lld,\"ub2_09\":%lld,\"ce_mean\":%.6f,\"acc09_boot\":[%.6f,%.6f]}", m.c_str(),
                static_cast<long long>(g->acc[0].k), static_cast<long long>(g->acc[1].k),
                static_cast<long long>(g->upper[1][1].k), g->efficiency->mean, g->acc[1].bootstrap->low,
                g->acc[1].bootstrap->high);
  }
  if (!rep.comparisons.empty())
    std::printf(",\"compare_09\":{\"a_only\":%lld,\"b_only\":%lld,\"mcnemar_p\":%.6g}",
                static_cast<long long>(rep.comparisons[1].a_only), static_cast<long long>(rep.comparisons[1].b_only),
                rep.comparisons[1].mcnemar_p);
  std::printf(",\"statistics\":%zu}\n", rep.rows.size());
  return 0;
}
