// Full OG per frame (640x480, a 100x100 px box on the target): table fit + box -> points ->
// table removal -> clustering -> centroid + grasp, timed with Google Benchmark; then the
// accuracy over seeded scenes, and the same crops written for Open3D (open3d_compare.py).
//   bench_grasp [--crops DIR] [google benchmark flags]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "imdial/grasp/og.h"
#include "imdial/grasp/synth.h"

using namespace imdial;
using namespace imdial::grasp;

namespace {

struct Frame {
  RenderedScene scene;
  Box box;  // 100x100 around the target's box centre
};

Frame make_frame(const std::string& preset, std::uint64_t seed, double distance) {
  auto s = preset_scene(preset);
  s->noise.seed = seed;
  s->camera.distance = distance;
  Frame f{render_scene(*s), {}};
  const Box& b = f.scene.objects[0].box;
  const double cx = (b.x1 + b.x2) / 2, cy = (b.y1 + b.y2) / 2;
  f.box = Box{cx - 50, cy - 50, cx + 50, cy + 50};
  return f;
}

const Frame& frame() {
  static const Frame f = make_frame("clutter", 1, 0.7);
  return f;
}

void BM_OgFullFrame(benchmark::State& st) {
  const Frame& f = frame();
  for (auto _ : st) {
    OgResult r = run_og(f.scene.cloud, f.box);
    benchmark::DoNotOptimize(r.grasp_point);
  }
}
BENCHMARK(BM_OgFullFrame)->Unit(benchmark::kMillisecond);

void BM_TableFit(benchmark::State& st) {
  const Frame& f = frame();
  for (auto _ : st) benchmark::DoNotOptimize(fit_table(f.scene.cloud));
}
BENCHMARK(BM_TableFit)->Unit(benchmark::kMillisecond);

void BM_OgGivenTable(benchmark::State& st) {
  const Frame& f = frame();
  const Plane t = *fit_table(f.scene.cloud);
  for (auto _ : st) {
    OgResult r = run_og(f.scene.cloud, f.box, t);
    benchmark::DoNotOptimize(r.grasp_point);
  }
}
BENCHMARK(BM_OgGivenTable)->Unit(benchmark::kMillisecond);

void BM_PaperRule(benchmark::State& st) {
  const Frame& f = frame();
  for (auto _ : st) {
    OgResult r = run_paper_rule(f.scene.cloud, f.box);
    benchmark::DoNotOptimize(r.centroid);
  }
}
BENCHMARK(BM_PaperRule)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path crops;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--crops") == 0 && i + 1 < argc) crops = argv[++i];
    else rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  // Accuracy over 20 seeded frames (clutter and single, 0.55-1.0 m): error to the true centre.
  double e_ours = 0, e_mean = 0, e_paper = 0;
  int n_frames = 0;
  if (!crops.empty()) std::filesystem::create_directories(crops);
  std::ofstream index;
  if (!crops.empty()) index.open(crops / "index.txt");
  for (int k = 0; k < 20; ++k) {
    const Frame f = make_frame(k % 2 ? "single" : "clutter", 100 + k, 0.55 + 0.45 * (k / 19.0));
    const Eigen::Vector3d c = f.scene.objects[0].centre;
    // Each rule three times on the crop, the median time kept (open3d_compare.py times its own
    // three runs per crop the same way).
    OgResult o, p;
    double t_ours[3], t_paper[3];
    for (int rep = 0; rep < 3; ++rep) {
      o = run_og(f.scene.cloud, f.box);
      p = run_paper_rule(f.scene.cloud, f.box);
      t_ours[rep] = o.time_ms;
      t_paper[rep] = p.time_ms;
    }
    std::sort(t_ours, t_ours + 3);
    std::sort(t_paper, t_paper + 3);
    e_ours += (o.grasp_point - c).norm() * 1000;
    e_mean += (o.centroid - c).norm() * 1000;
    e_paper += (p.centroid - c).norm() * 1000;
    ++n_frames;
    if (!crops.empty()) {
      // The box's valid points as float32 xyz, for Open3D on the same crop.
      const PixelRect r = pixel_rect(f.box, f.scene.cloud.width, f.scene.cloud.height);
      std::vector<float> xyz;
      for (int v = r.v0; v < r.v1; ++v)
        for (int u = r.u0; u < r.u1; ++u) {
          const auto& q = f.scene.cloud.points[static_cast<std::size_t>(v) * f.scene.cloud.width + u];
          if (std::isfinite(q.z())) xyz.insert(xyz.end(), {q.x(), q.y(), q.z()});
        }
      const std::string name = "crop" + std::to_string(k) + ".f32";
      std::ofstream(crops / name, std::ios::binary).write(reinterpret_cast<const char*>(xyz.data()), xyz.size() * 4);
      index << name << ' ' << c.x() << ' ' << c.y() << ' ' << c.z() << ' ' << t_ours[1] << ' ' << (o.grasp_point - c).norm() * 1000
            << ' ' << (p.centroid - c).norm() * 1000 << ' ' << t_paper[1] << '\n';
    }
  }
  std::printf("accuracy over %d frames (error to the true solid centre, mm): ours grasp_point %.1f, ours mean-of-kept %.1f, "
              "paper rule (box + RANSAC + mean) %.1f\n",
              n_frames, e_ours / n_frames, e_mean / n_frames, e_paper / n_frames);
  return 0;
}
