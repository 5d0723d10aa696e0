// Depth hole filling on a synthetic frame: builds the SPD holes-only system, solves it with
// CHOLMOD (median of R runs, 5 by default, as fill_compare.py), reports the hole MAE against the exact render, and writes the system
// for scipy (fill_compare.py solves the same system in the same run).
//   bench_fill DIR [--repeat R]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "imdial/grasp/fill.h"
#include "imdial/grasp/synth.h"

using namespace imdial::grasp;

template <class T>
void dump(const std::filesystem::path& p, const std::vector<T>& v) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

int main(int argc, char** argv) {
  if (argc != 2 && !(argc == 4 && std::string(argv[2]) == "--repeat")) {
    std::fprintf(stderr, "usage: bench_fill DIR [--repeat R]\n");
    return 2;
  }
  const int repeat = argc == 4 ? std::max(1, std::atoi(argv[3])) : 5;
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  auto s = preset_scene("clutter");
  s->noise.enabled = false;
  const RenderedScene r = render_scene(*s);
  const int W = r.cloud.width, H = r.cloud.height;
  // Holes: 3% isolated pixels and 8 blocks of 20-40 x 15-30 px, on surfaces with known depth.
  std::vector<float> d = r.depth_exact;
  std::uint64_t x = 12345;
  auto rnd = [&]() { return (x = x * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; };
  for (auto& z : d)
    if (rnd() % 100 < 3) z = 0;
  for (int k = 0; k < 8; ++k) {
    const int w = 20 + rnd() % 21, h = 15 + rnd() % 16, u0 = 150 + rnd() % 300, v0 = 100 + rnd() % 250;
    for (int v = v0; v < v0 + h; ++v)
      for (int u = u0; u < u0 + w; ++u) d[static_cast<std::size_t>(v) * W + u] = 0;
  }
  const auto t0 = std::chrono::steady_clock::now();
  FillSystem sys = build_fill_system(d, r.color, W, H);
  const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::vector<double> times, sol;
  for (int rep = 0; rep < repeat; ++rep) {
    FillStats st;
    auto xs = solve_cholmod(sys, &st);
    if (!xs) {
      std::fprintf(stderr, "%s\n", xs.error().str().c_str());
      return 2;
    }
    times.push_back(st.solve_ms);
    sol = std::move(*xs);
  }
  std::sort(times.begin(), times.end());
  const double median = times.size() % 2 ? times[times.size() / 2] : (times[times.size() / 2 - 1] + times[times.size() / 2]) / 2;
  double mae = 0, rmse = 0;
  int n = 0;
  for (int k = 0; k < sys.n; ++k) {
    const float truth = r.depth_exact[sys.pixel[k]];
    if (!(truth > 0)) continue;  // background: no true depth
    const double e = sol[k] - truth;
    mae += std::abs(e), rmse += e * e, ++n;
  }
  dump(dir / "row.i32", sys.row);
  dump(dir / "col.i32", sys.col);
  dump(dir / "val.f64", sys.value);
  dump(dir / "rhs.f64", sys.rhs);
  dump(dir / "sol.f64", sol);
  std::vector<double> truth(sys.n);
  for (int k = 0; k < sys.n; ++k) truth[k] = r.depth_exact[sys.pixel[k]];
  dump(dir / "truth.f64", truth);
  std::printf("fill 640x480: %d unknowns, %zu stored nonzeros, build %.1f ms, CHOLMOD analyze+factorize+solve %.1f ms (median of %d, best %.1f), "
              "hole MAE %.2f mm, RMSE %.2f mm over %d holes with true depth\n",
              sys.n, sys.value.size(), build_ms, median, repeat, times.front(), mae / n * 1000, std::sqrt(rmse / n) * 1000, n);
  std::printf("CHOLMOD_MS %.3f\n", median);
  return 0;
}
