// Runtime overhead per dialogue with a canned zero-cost backend (so module time is excluded),
// beside the same dialogues with the baseline modules in-process and through the module server.
// Counters: trips = module round trips per dialogue; ref_calls = the reference notebook's module
// calls for the same dialogue (2|R|+2 per round, |R| accumulated without merging).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "imdial/formats/atomic_file.h"
#include "imdial/runtime/baseline.h"
#include "imdial/runtime/dialogue.h"

using namespace imdial;
using namespace imdial::runtime;

namespace {

// Answers from tables computed once: the cost left is the runtime's.
class CannedBackend : public ModuleBackend {
 public:
  explicit CannedBackend(const Scene& s) {
    for (std::size_t i = 0; i < 5 && i < s.regions.size(); ++i) {
      propose_.boxes.push_back(s.regions[i].box);
      propose_.scores.push_back(-0.1 * static_cast<double>(i + 1));
    }
  }
  bool resolves_question_refs() const override { return true; }  // questions are not read
  Result<std::vector<ModuleResult>> call(const Scene&, const std::vector<ModuleCall>& calls) override {
    std::vector<ModuleResult> out(calls.size());
    for (std::size_t i = 0; i < calls.size(); ++i) {
      const ModuleCall& c = calls[i];
      ModuleResult& r = out[i];
      if (c.kind == CallKind::kPropose) r = propose_;
      else if (c.kind == CallKind::kAsk) r.questions.assign(c.boxes.size(), "Do you need the thing?");
      else {
        r.scores.resize(c.boxes.size());
        for (std::size_t k = 0; k < c.boxes.size(); ++k) r.scores[k] = -0.05 * static_cast<double>(k + 1);
      }
    }
    ++trips_;
    return out;
  }

 private:
  ModuleResult propose_;
};

Record scene_record() {
  SyntheticOptions o;
  o.count = 1;
  o.seed = 5;
  Record r = make_synthetic_dataset(o)[0];
  // Seven regions so that five proposals are possible.
  while (r.regions.size() < 7) r.regions.push_back({{600, 400, 630, 470}, "extra", std::nullopt});
  for (std::size_t i = 0; i < r.regions.size(); ++i) r.regions[i].box.x1 += static_cast<double>(i);
  return r;
}

void BM_RuntimeOverhead(benchmark::State& state) {
  const Record rec = scene_record();
  const Scene scene = make_scene(rec, "data.jsonl");
  CannedBackend backend(scene);
  auto user = make_oracle_user({});
  DialogueOptions o;
  o.rounds = 3;
  o.strategy = static_cast<Strategy>(state.range(0));
  if (state.range(1) != 0) o.merge_iou = 0.9;
  std::size_t trips = 0, cands = 0;
  for (auto _ : state) {
    auto t = run_dialogue(rec, scene, backend, user.get(), o);
    std::string line = format_trace(*t);
    benchmark::DoNotOptimize(line);
    trips = t->trips;
    cands = 0;
    for (const auto& r : t->rounds) cands += 2 * r.candidates.size() + 2;
  }
  state.SetLabel(std::string(to_string(o.strategy)) + (o.merge_iou ? " merge" : " no-merge") + " T=3");
  state.counters["trips"] = static_cast<double>(trips);
  state.counters["ref_calls"] = static_cast<double>(cands);
}
BENCHMARK(BM_RuntimeOverhead)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMicrosecond);

void BM_BaselineInProcess(benchmark::State& state) {
  SyntheticOptions so;
  so.count = 200;
  auto model = train_baseline(make_synthetic_dataset(so));
  auto backend = make_baseline_backend(*model);
  const Record rec = scene_record();
  const Scene scene = make_scene(rec, "data.jsonl");
  auto user = make_oracle_user({});
  DialogueOptions o;
  o.strategy = static_cast<Strategy>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(run_dialogue(rec, scene, *backend, user.get(), o));
  state.SetLabel(std::string(to_string(o.strategy)) + " T=3, baseline modules in-process");
}
BENCHMARK(BM_BaselineInProcess)->Arg(0)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_BaselineModuleServer(benchmark::State& state) {
  SyntheticOptions so;
  so.count = 200;
  auto model = train_baseline(make_synthetic_dataset(so));
  const auto path = std::filesystem::temp_directory_path() / "imdial_bench_runtime_model.json";
  (void)write_file_atomically(path, format_baseline_model(*model));
  auto backend = open_backend("process:" + std::string(IMDIAL_BINARY) + " module-server --backend baseline:" + path.string());
  if (!backend) {
    state.SkipWithError(backend.error().str().c_str());
    return;
  }
  const Record rec = scene_record();
  const Scene scene = make_scene(rec, "data.jsonl");
  auto user = make_oracle_user({});
  DialogueOptions o;
  o.strategy = static_cast<Strategy>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(run_dialogue(rec, scene, **backend, user.get(), o));
  state.SetLabel(std::string(to_string(o.strategy)) + " T=3, baseline via module-server child");
  (void)(*backend)->close();
}
BENCHMARK(BM_BaselineModuleServer)->Arg(0)->Arg(2)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
