// Scene synthesis: exact geometry, noise model, meshes from assimp-testmodels.
#include <gtest/gtest.h>

#include "support/test_support.h"

#include <filesystem>

#include "imdial/formats/input_file.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/grasp/synth.h"

namespace imdial::grasp {
namespace {

const std::filesystem::path kModels = "/usr/share/assimp/models";

TEST(Synth, PrimitiveCentroids) {
  EXPECT_LT(solid_centroid(make_box({0.1, 0.2, 0.3})).norm(), 1e-12);
  Mesh cyl = make_cylinder(0.03, 0.1);
  for (auto& v : cyl.vertices) v.z() += 0.05;  // base on z = 0
  EXPECT_NEAR(solid_centroid(cyl).z(), 0.05, 1e-9);
  EXPECT_LT(solid_centroid(make_sphere(0.05)).norm(), 1e-9);
}

TEST(Synth, ExactRenderPutsPointsOnTheTableAndObject) {
  auto s = preset_scene("single");
  s->noise.enabled = false;
  const RenderedScene r = render_scene(*s);
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_GT(r.objects[0].pixels, 3000u);
  std::size_t table = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    if (r.cloud.labels[i] != 1) continue;
    ++table;
    const Eigen::Vector3d p = r.cloud.points[i].cast<double>();
    ASSERT_LT(std::abs(r.table_plane.head<3>().dot(p) + r.table_plane[3]), 1e-4);
  }
  EXPECT_GT(table, 100000u);
  // The box of the object contains the projection of its centre.
  const Eigen::Vector2d c = project(r.objects[0].centre, s->camera.intrinsics);
  EXPECT_GT(c.x(), r.objects[0].box.x1);
  EXPECT_LT(c.x(), r.objects[0].box.x2);
}

TEST(Synth, NoiseGrowsWithDistanceSquared) {
  auto near = preset_scene("single");
  near->camera.distance = 0.5;
  auto far = preset_scene("single");
  far->camera.distance = 1.0;
  auto spread = [](const SynthScene& s) {
    const RenderedScene r = render_scene(s);
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < r.cloud.size(); ++i)
      if (r.cloud.labels[i] == 1 && r.cloud.valid(i)) {
        const double d = r.table_plane.head<3>().dot(r.cloud.points[i].cast<double>()) + r.table_plane[3];
        sum += d * d;
        ++n;
      }
    return std::sqrt(sum / n);
  };
  const double a = spread(*near), b = spread(*far);
  EXPECT_GT(b / a, 2.5);  // ~4x in sigma (plus the fixed 1 mm quantisation)
}

TEST(Synth, HolesAndDropout) {
  auto s = preset_scene("single");
  s->noise.dropout = 0.05;
  s->noise.hole_patches = 5;
  const RenderedScene r = render_scene(*s);
  std::size_t surf = 0, invalid = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i)
    if (r.depth_exact[i] > 0) ++surf, invalid += !r.cloud.valid(i);
  EXPECT_GT(static_cast<double>(invalid) / surf, 0.05);
}

TEST(Synth, MeshesFromAssimpTestModels) {
  ASSERT_TRUE(std::filesystem::exists(kModels)) << "assimp-testmodels not installed (scripts/install-deps.sh installs it)";
  for (const char* f : {"OBJ/box.obj", "PLY/cube.ply", "STL/Wuson.stl", "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb"}) {
    auto m = load_mesh(kModels / f);
    ASSERT_TRUE(m.ok()) << f << ": " << m.error().str();
    EXPECT_GT(m->faces.size(), 10u) << f;
    normalize_mesh(*m, 0.1);
    Eigen::Vector3d lo = m->vertices[0], hi = lo;
    for (const auto& v : m->vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    EXPECT_NEAR((hi - lo).maxCoeff(), 0.1, 1e-9) << f;
  }
  auto cube = load_mesh(kModels / "OBJ/box.obj");
  normalize_mesh(*cube, 0.1);
  EXPECT_LT(solid_centroid(*cube).norm(), 1e-6);
}

TEST(Synth, MalformedMeshesGiveErrors) {
  ASSERT_TRUE(std::filesystem::exists(kModels)) << "assimp-testmodels not installed (scripts/install-deps.sh installs it)";
  for (const char* f : {"invalid/empty.obj", "invalid/malformed.obj", "invalid/empty.ply"}) {
    auto m = load_mesh(kModels / f);
    ASSERT_FALSE(m.ok()) << f;
    const std::string e = m.error().str();
    EXPECT_EQ(e.rfind((kModels / f).string() + ": mesh: ", 0), 0u) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
  EXPECT_EQ(load_mesh("/nonexistent.stl").error().str(), "/nonexistent.stl: mesh: cannot open file");
}

TEST(Synth, WriteSceneFiles) {
  const ::imdial::testing::TempDir tmp;  // per process: concurrent test runs must not share paths
  const auto dir = tmp / "synth_write";
  auto s = preset_scene("stacked");
  const RenderedScene r = render_scene(*s);
  ASSERT_TRUE(write_scene(r, s->camera, dir).ok());
  auto back = read_pcd(dir / "scene.pcd");
  ASSERT_TRUE(back.ok()) << back.error().str();
  EXPECT_EQ(back->labels, r.cloud.labels);
  auto depth = read_depth_png(dir / "depth.png", s->camera.intrinsics, 0.001, dir / "color.png");
  ASSERT_TRUE(depth.ok()) << depth.error().str();
  EXPECT_EQ(depth->valid_count(), r.cloud.valid_count());
  EXPECT_EQ(depth->colors, r.cloud.colors);
  auto truth = read_input(dir / "truth.json", "a file");
  ASSERT_TRUE(truth.ok());
  EXPECT_NE(truth->find("\"name\":\"top\""), std::string::npos);
  EXPECT_FALSE(preset_scene("nope").ok());
}

}  // namespace
}  // namespace imdial::grasp
