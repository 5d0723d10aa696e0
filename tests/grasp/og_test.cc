// OG on synthetic scenes with known answers.
#include <gtest/gtest.h>

#include "imdial/grasp/og.h"
#include "imdial/grasp/synth.h"

namespace imdial::grasp {
namespace {

RenderedScene render(const std::string& preset, bool noise = true, std::uint64_t seed = 3) {
  auto s = preset_scene(preset);
  EXPECT_TRUE(s.ok());
  s->noise.enabled = noise;
  s->noise.seed = seed;
  return render_scene(*s);
}

double mm(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm() * 1000; }

TEST(TableFit, RecoversTheTablePlane) {
  const RenderedScene r = render("clutter");
  auto t = fit_table(r.cloud);
  ASSERT_TRUE(t.ok()) << t.error().str();
  const Eigen::Vector3d n = r.table_plane.head<3>();
  EXPECT_GT(t->normal.dot(n), std::cos(1.0 * M_PI / 180));  // within 1 degree
  EXPECT_NEAR(t->d, r.table_plane[3], 0.005);
}

TEST(TableFit, ZeroThresholdIsRejected) {
  TableParams p;
  p.threshold = 0;
  EXPECT_EQ(fit_table(render("single").cloud, p).error().str(), "plane_threshold: must be > 0 (PCL's default 0 makes every fit fail)");
}

TEST(Og, SingleBoxCentroidAndBiasCorrectedGraspPoint) {
  const RenderedScene r = render("single");
  const ObjectTruth& t = r.objects[0];
  OgResult o = run_og(r.cloud, t.box);
  ASSERT_TRUE(o.graspable()) << o.detail;
  // The mean of the visible points matches the visible centroid, but is biased towards the camera.
  EXPECT_LT(mm(o.centroid, t.visible_centroid), 5.0);
  EXPECT_GT(mm(o.centroid, t.centre), 20.0);
  EXPECT_LT(o.centroid.norm(), t.centre.norm());
  // The bias-corrected grasp point recovers the true solid centre.
  EXPECT_LT(mm(o.grasp_point, t.centre), 8.0);
  EXPECT_NEAR(o.height, 0.12, 0.008);
  // 6 cm square footprint (yawed 20 deg): width 6-8.5 cm + margin fits the 10 cm gripper.
  EXPECT_GT(o.pose.width, 0.065);
  EXPECT_LT(o.pose.width, 0.10);
  EXPECT_NEAR(o.pose.approach.dot(-r.table_plane.head<3>()), 1.0, 0.01);
  EXPECT_FALSE(o.pose.yaw_defined);  // square: no preferred axis
}

TEST(Og, ClutterKeepsTheTargetNotTheDistractor) {
  const RenderedScene r = render("clutter");
  const ObjectTruth& t = r.objects[0];
  // A box inflated towards the distractor 8 mm away, so both are inside it.
  Box b = t.box;
  b.x2 += 25;
  OgResult ours = run_og(r.cloud, b);
  OgResult paper = run_paper_rule(r.cloud, b);
  ASSERT_TRUE(ours.localised()) << ours.detail;
  ASSERT_TRUE(paper.localised());
  std::size_t wrong = 0;
  for (auto i : ours.kept) wrong += r.cloud.labels[i] != t.label;
  EXPECT_LT(static_cast<double>(wrong) / ours.kept.size(), 0.02);
  EXPECT_LT(mm(ours.grasp_point, t.centre), 10.0);
  EXPECT_GT(mm(paper.centroid, t.centre), mm(ours.grasp_point, t.centre) + 10);
  EXPECT_GE(ours.clusters, 2u);
}

// Share of the kept points that carry `label`, and how many of the object's pixels were kept.
struct Purity {
  double precision = 0;
  std::size_t kept_of_object = 0;
};
Purity purity(const OgResult& o, const OrganizedCloud& c, std::uint32_t label) {
  Purity p;
  for (auto i : o.kept) p.kept_of_object += c.labels[i] == label;
  p.precision = o.kept.empty() ? 0 : static_cast<double>(p.kept_of_object) / o.kept.size();
  return p;
}

SceneObject box_object(const std::string& name, const Eigen::Vector3d& size, const Eigen::Vector2d& at, std::array<std::uint8_t, 3> col,
                       double z = 0) {
  SceneObject o;
  o.name = name;
  o.mesh = make_box(size);
  o.position = at;
  o.color = col;
  o.z_offset = z;
  return o;
}

// learn28-like: a tall post stands in front of a long low box and splits its image in two. In
// the target's box the post's cluster is as large as either half of the target, but it goes on
// above and below the box; the two halves stay inside it.
TEST(Og, OccluderOverflowingTheBoxIsNotTheTarget) {
  SynthScene s;
  s.objects.push_back(box_object("target", {0.18, 0.06, 0.07}, {0, 0}, {200, 60, 40}));
  s.objects.push_back(box_object("post", {0.05, 0.04, 0.22}, {0, -0.10}, {40, 90, 200}));
  s.noise.seed = 5;
  const RenderedScene r = render_scene(s);
  const ObjectTruth& t = r.objects[0];
  ASSERT_GT(t.pixels, 1000u);
  OgResult o = run_og(r.cloud, t.box);
  ASSERT_TRUE(o.localised()) << o.detail;
  const Purity p = purity(o, r.cloud, t.label);
  EXPECT_GT(p.precision, 0.98);
  EXPECT_GT(static_cast<double>(p.kept_of_object) / t.pixels, 0.8);  // both halves
  EXPECT_LT(mm(o.centroid, t.visible_centroid), 10.0);
  // Without the context ring only the largest cluster (and its fragments) can be chosen: the
  // post, or one half of the target.
  OgParams blind;
  blind.context_margin = 0;
  OgResult b = run_og(r.cloud, t.box, blind);
  ASSERT_TRUE(b.localised()) << b.detail;
  EXPECT_GT(mm(b.centroid, t.visible_centroid), 30.0);
}

// Two touching boxes of different heights, one standing on the other: no depth jump where the
// upper box's front face meets the lower box's top face, only a concave crease. Each box's box
// holds part of the other.
TEST(Og, StackedBoxesAreCutAtTheConcaveCrease) {
  for (double azimuth : {0.0, 35.0}) {
    auto s = preset_scene("stacked");
    ASSERT_TRUE(s.ok());
    s->camera.azimuth_deg = azimuth;
    s->noise.seed = 7;
    const RenderedScene r = render_scene(*s);
    for (const ObjectTruth& t : r.objects) {
      SCOPED_TRACE(t.name + " azimuth " + std::to_string(azimuth));
      OgResult o = run_og(r.cloud, t.box);
      ASSERT_TRUE(o.localised()) << o.detail;
      const Purity p = purity(o, r.cloud, t.label);
      EXPECT_GT(p.precision, 0.97);
      EXPECT_GT(static_cast<double>(p.kept_of_object) / t.pixels, 0.8);
      EXPECT_LT(mm(o.centroid, t.visible_centroid), 8.0);
      EXPECT_NEAR(o.height, t.height, 0.01);
      OgParams uncut;
      uncut.concave_angle_deg = 0;
      OgResult u = run_og(r.cloud, t.box, uncut);
      ASSERT_TRUE(u.localised()) << u.detail;
      // Uncut, the lower box's cluster takes in the upper box's lower part (precision ~0.67 here).
      if (t.name == "bottom") {
        EXPECT_LT(purity(u, r.cloud, t.label).precision, 0.85);
      }
    }
  }
}

TEST(Og, SegmentationParametersAreChecked) {
  OgParams p;
  p.concave_angle_deg = 180;
  EXPECT_EQ(p.check().error().str(), "concave_angle_deg: must be in [0, 180)");
  p = OgParams{};
  p.context_margin = -0.1;
  EXPECT_EQ(p.check().error().str(), "context_margin: must be in [0, 2]");
}

TEST(Og, RoundCanCentreAndUndefinedYaw) {
  const RenderedScene r = render("round");
  const ObjectTruth& t = r.objects[0];
  OgResult o = run_og(r.cloud, t.box);
  ASSERT_TRUE(o.graspable()) << o.detail;
  EXPECT_LT(mm(o.grasp_point, t.centre), 8.0);
  EXPECT_FALSE(o.pose.yaw_defined);
  EXPECT_NEAR(o.pose.width, 0.066 + 0.01, 0.01);
}

TEST(Og, YawFollowsTheMinorAxis) {
  auto s = preset_scene("single");
  s->objects[0].mesh = make_box({0.14, 0.04, 0.05});
  s->objects[0].yaw_deg = 30;
  const RenderedScene r = render_scene(*s);
  OgResult o = run_og(r.cloud, r.objects[0].box);
  ASSERT_TRUE(o.graspable()) << o.detail;
  EXPECT_TRUE(o.pose.yaw_defined);
  EXPECT_NEAR(o.pose.width, 0.05, 0.008);
  // The closing direction is the box's short side: perpendicular to its long side in the table.
  const Eigen::Matrix3d table_from_cam = r.camera_from_table.linear().transpose();
  const Eigen::Vector3d closing_in_table = table_from_cam * o.pose.closing;
  const Eigen::Vector3d long_side(std::cos(30 * M_PI / 180), std::sin(30 * M_PI / 180), 0);
  EXPECT_LT(std::abs(closing_in_table.dot(long_side)), 0.1);
}

TEST(Og, FailureReasons) {
  const RenderedScene r = render("single");
  EXPECT_EQ(run_og(r.cloud, Box{700, 10, 800, 50}).failure, Failure::kEmptyBox);
  // A box on bare table: nothing above it.
  EXPECT_EQ(run_og(r.cloud, Box{5, 440, 60, 478}).failure, Failure::kNothingAboveTable);
  OrganizedCloud holes = r.cloud;
  for (auto& p : holes.points) p = Eigen::Vector3f::Constant(NAN);
  EXPECT_EQ(run_og(holes, r.objects[0].box).failure, Failure::kNoTable);
  Plane t = *fit_table(r.cloud);
  EXPECT_EQ(run_og(holes, r.objects[0].box, t).failure, Failure::kNoValidPoints);
  OgParams narrow;
  narrow.max_opening = 0.05;
  OgResult o = run_og(r.cloud, r.objects[0].box, t, narrow);
  EXPECT_EQ(o.failure, Failure::kTooWide);
  EXPECT_TRUE(o.localised());
  EXPECT_NE(o.detail.find("the gripper opens 50 mm"), std::string::npos) << o.detail;
}

TEST(Og, PixelRectUsesPixelCentres) {
  PixelRect r = pixel_rect(Box{10, 20, 15.4, 22.6}, 640, 480);
  EXPECT_EQ(r.u0, 10);
  EXPECT_EQ(r.u1, 15);
  EXPECT_EQ(r.v0, 20);
  EXPECT_EQ(r.v1, 23);
  EXPECT_TRUE(pixel_rect(Box{-50, -50, -1, -1}, 640, 480).empty());
}

}  // namespace
}  // namespace imdial::grasp
