// imdial replay --og paper|full: the choice parses in one place, each rule's target reaches the
// output, and every output line says which rule ran.
#include <gtest/gtest.h>

#include <simdjson.h>

#include <filesystem>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/grasp/replay.h"
#include "imdial/grasp/synth.h"
#include "support/test_support.h"

namespace imdial::grasp {
namespace {

namespace fs = std::filesystem;

// The clutter scene's target with its box widened towards the distractor 8 mm away: the paper's
// rule and the full pipeline give targets centimetres apart there (og_test.cc), so a test cannot
// mistake one for the other.
struct Scene {
  RenderedScene rendered;
  Box box;
};
Scene clutter() {
  auto s = preset_scene("clutter");
  s->noise.seed = 5;
  Scene out{render_scene(*s), {}};
  out.box = out.rendered.objects[0].box;
  out.box.x2 += 25;
  return out;
}

double mm(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm() * 1000; }

// The numbers of a JSON array field of one output line.
Eigen::Vector3d vec3(const std::string& line, const char* key) {
  simdjson::dom::parser parser;
  simdjson::dom::element root = parser.parse(line);
  simdjson::dom::array a = root[key].get_array();
  Eigen::Vector3d v;
  int k = 0;
  for (double x : a) v[k++] = x;
  return v;
}
std::string field(const std::string& line, const char* key) {
  simdjson::dom::parser parser;
  simdjson::dom::element root = parser.parse(line);
  return std::string(std::string_view(root[key].get_string()));
}

TEST(OgRule, ParsesFullAndPaperAndNamesBothOnABadValue) {
  EXPECT_EQ(*parse_og_rule("full"), OgRule::kFull);
  EXPECT_EQ(*parse_og_rule("paper"), OgRule::kPaper);
  EXPECT_EQ(to_string(OgRule::kFull), "full");
  EXPECT_EQ(to_string(OgRule::kPaper), "paper");
  EXPECT_EQ(parse_og_rule("Paper").error().message, "unknown rule 'Paper' (expected full or paper)");
  EXPECT_EQ(parse_og_rule("").error().message, "unknown rule '' (expected full or paper)");
  EXPECT_EQ(ReplayOptions{}.rule, OgRule::kFull);  // the documented default
}

TEST(OgRule, PaperIsThePaperRulesTargetWithAPoseFullIsThePipeline) {
  const Scene s = clutter();
  const OrganizedCloud& cloud = s.rendered.cloud;
  auto table = fit_table(cloud);
  ASSERT_TRUE(table.ok());
  const OgResult paper_rule = run_paper_rule(cloud, s.box);
  const OgResult og = run_og(cloud, s.box, *table);
  ASSERT_TRUE(paper_rule.localised());
  ASSERT_TRUE(og.localised());
  ASSERT_GT(mm(paper_rule.centroid, og.centroid), 10.0);  // else the test could not tell them apart

  const OgResult paper = run_rule(OgRule::kPaper, cloud, s.box, *table, OgParams{}, PaperParams{});
  ASSERT_TRUE(paper.localised()) << paper.detail;
  EXPECT_EQ(paper.centroid, paper_rule.centroid);
  EXPECT_EQ(paper.grasp_point, paper_rule.centroid);  // the paper grasps at the mean
  EXPECT_EQ(paper.pose.position, paper_rule.centroid);
  EXPECT_EQ(paper.kept, paper_rule.kept);
  EXPECT_EQ(paper.plane_points, paper_rule.plane_points);
  // The pose is made as the pipeline's, in the frame's table.
  EXPECT_EQ(paper.table.normal, table->normal);
  EXPECT_NEAR(paper.pose.approach.dot(-table->normal), 1.0, 1e-9);
  EXPECT_NEAR(paper.pose.closing.dot(table->normal), 0.0, 1e-9);
  EXPECT_GT(paper.pose.width, 0.0);

  const OgResult full = run_rule(OgRule::kFull, cloud, s.box, *table, OgParams{}, PaperParams{});
  EXPECT_EQ(full.centroid, og.centroid);
  EXPECT_EQ(full.grasp_point, og.grasp_point);
  EXPECT_EQ(full.kept, og.kept);

  // Without a fitted table, run_rule fits it: the same targets.
  EXPECT_EQ(run_rule(OgRule::kPaper, cloud, s.box, OgParams{}, PaperParams{}).centroid, paper_rule.centroid);
  EXPECT_EQ(run_rule(OgRule::kFull, cloud, s.box, OgParams{}, PaperParams{}).centroid, og.centroid);
}

TEST(OgRule, PaperRuleFailuresPassThrough) {
  const Scene s = clutter();
  auto table = fit_table(s.rendered.cloud);
  ASSERT_TRUE(table.ok());
  const OgResult off = run_rule(OgRule::kPaper, s.rendered.cloud, Box{700, 10, 720, 20}, *table, OgParams{}, PaperParams{});
  EXPECT_EQ(off.failure, Failure::kEmptyBox);
  OgParams narrow;
  narrow.max_opening = 0.01;  // nothing fits a 1 cm gripper: the pose's width check applies
  const OgResult wide = run_rule(OgRule::kPaper, s.rendered.cloud, s.box, *table, narrow, PaperParams{});
  EXPECT_EQ(wide.failure, Failure::kTooWide);
  EXPECT_TRUE(wide.localised());
}

// A dataset of one record on the clutter scene and episodes: a box, and null (no_box).
struct Episodes {
  testing::TempDir dir;
  Scene scene = clutter();
  ReplayOptions options(OgRule rule) const {
    ReplayOptions o;
    o.episodes = dir / "traces.jsonl";
    o.dataset = dir / "data.imdial.jsonl";
    o.output = dir / "grasps.jsonl";
    o.rule = rule;
    return o;
  }
  Episodes() {
    auto s = preset_scene("clutter");
    s->noise.seed = 5;
    EXPECT_TRUE(write_scene(scene.rendered, s->camera, dir.path()).ok());
    Record rec;
    rec.id = "syn-0";
    rec.split = Split::kVal;
    rec.image = ImageRef{"color.png", 640, 480, ""};
    rec.cloud = CloudRef{"scene.pcd", CloudFormat::kPcd, std::nullopt, std::nullopt};
    for (const auto& o : scene.rendered.objects) rec.regions.push_back(Region{o.box, o.name, std::nullopt});
    rec.utterance = "I am thirsty";
    rec.candidates = {0, 1, 2};
    rec.target = 0;
    EXPECT_TRUE(write_imdial_file(dir / "data.imdial.jsonl", {rec}).ok());
    const Box& b = scene.box;
    const std::string box = "[" + std::to_string(b.x1) + "," + std::to_string(b.y1) + "," + std::to_string(b.x2) + "," +
                            std::to_string(b.y2) + "]";
    EXPECT_TRUE(write_file_atomically(dir / "traces.jsonl",
                                      "{\"id\":\"syn-0\",\"box\":" + box + "}\n{\"id\":\"syn-0\",\"box\":null}\n").ok());
  }
};

TEST(OgRule, EveryReplayLineRecordsTheRule) {
  Episodes e;
  for (OgRule rule : {OgRule::kFull, OgRule::kPaper}) {
    auto s = run_replay(e.options(rule));
    ASSERT_TRUE(s.ok()) << s.error().str();
    ASSERT_EQ(s->lines.size(), 2u);
    for (const auto& line : s->lines) EXPECT_EQ(field(line, "og"), to_string(rule)) << line;
    EXPECT_EQ(field(s->lines[1], "failure"), "no_box");
    EXPECT_EQ(testing::slurp(e.options(rule).output), s->lines[0] + "\n" + s->lines[1] + "\n");
  }
}

TEST(OgRule, ReplayWritesThePaperRulesCentroid) {
  Episodes e;
  const OrganizedCloud cloud = *read_pcd(e.dir / "scene.pcd");
  auto paper = run_replay(e.options(OgRule::kPaper));
  auto full = run_replay(e.options(OgRule::kFull));
  ASSERT_TRUE(paper.ok() && full.ok());
  EXPECT_LT(mm(vec3(paper->lines[0], "centroid"), run_paper_rule(cloud, e.scene.box).centroid), 1e-3);
  EXPECT_LT(mm(vec3(paper->lines[0], "grasp_point"), run_paper_rule(cloud, e.scene.box).centroid), 1e-3);
  EXPECT_LT(mm(vec3(full->lines[0], "centroid"), run_og(cloud, e.scene.box).centroid), 1e-3);
  EXPECT_LT(mm(vec3(full->lines[0], "grasp_point"), run_og(cloud, e.scene.box).grasp_point), 1e-3);
}

TEST(Cli, ReplayOgPaperAndFull) {
  Episodes e;
  const fs::path pcd = e.dir / "scene.pcd";
  const OrganizedCloud cloud = *read_pcd(pcd);
  const std::string box = to_string(e.scene.box);
  const auto paper = testing::run_imdial({"replay", "--cloud", pcd.string(), "--box", box, "--og", "paper"});
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_EQ(field(paper.out, "og"), "paper");
  EXPECT_LT(mm(vec3(paper.out, "centroid"), run_paper_rule(cloud, e.scene.box).centroid), 1e-3) << paper.out;
  const auto full = testing::run_imdial({"replay", "--cloud", pcd.string(), "--box", box, "--og", "full"});
  ASSERT_EQ(full.exit_code, 0) << full.err;
  EXPECT_EQ(field(full.out, "og"), "full");
  EXPECT_LT(mm(vec3(full.out, "centroid"), run_og(cloud, e.scene.box).centroid), 1e-3) << full.out;
  const auto by_default = testing::run_imdial({"replay", "--cloud", pcd.string(), "--box", box});
  EXPECT_EQ(field(by_default.out, "og"), "full");
  // The summary on stderr names the rule.
  const auto to_file = testing::run_imdial({"replay", e.options(OgRule::kPaper).episodes.string(), "--dataset",
                                            e.options(OgRule::kPaper).dataset.string(), "--og", "paper", "-o",
                                            (e.dir / "out.jsonl").string()});
  ASSERT_EQ(to_file.exit_code, 0) << to_file.err;
  // (and the OG's time, which is not in the output)
  const std::string summary = "imdial replay: og paper, 2 episodes, 0 graspable, 2 with a failure reason -> " +
                              (e.dir / "out.jsonl").string() + "; OG time per box: median ";
  EXPECT_EQ(to_file.err.rfind(summary, 0), 0u) << to_file.err;
  EXPECT_EQ(to_file.err.substr(to_file.err.size() - 4), " ms\n") << to_file.err;
}

TEST(Cli, ReplayOgBadValueIsOneLineAndExit2) {
  const auto x = testing::run_imdial({"replay", "--cloud", "x.pcd", "--box", "1,2,3,4", "--og", "fast"});
  EXPECT_EQ(x.exit_code, 2);
  EXPECT_EQ(x.err, "imdial: --og: unknown rule 'fast' (expected full or paper)\n");
  EXPECT_EQ(x.out, "");
  const auto help = testing::run_imdial({"replay", "--help"});
  EXPECT_NE(help.out.find("paper (box points, RANSAC plane, mean; pose from its points); default full"), std::string::npos)
      << help.out;
}

}  // namespace
}  // namespace imdial::grasp
