// Replay and replay-bench: library calls on synthetic scenes, and the real binary end to end.
#include <array>
#include <gtest/gtest.h>

#include "support/test_support.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <filesystem>
#include <fstream>

#include "imdial/formats/input_file.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/grasp/replay.h"
#include "imdial/grasp/synth.h"

namespace imdial::grasp {
namespace {

namespace fs = std::filesystem;

// One folder per process (concurrent test runs must not share paths), removed at exit.
fs::path temp(const std::string& name) {
  static const ::imdial::testing::TempDir base;
  const fs::path d = base / ("grasp_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

RenderedScene write_preset(const fs::path& dir, const std::string& preset, std::uint64_t seed = 5) {
  auto s = preset_scene(preset);
  s->noise.seed = seed;
  RenderedScene r = render_scene(*s);
  EXPECT_TRUE(write_scene(r, s->camera, dir).ok());
  return r;
}

struct CliRun {
  int code;
  std::string out, err;
};
CliRun run(const std::string& args) {
  const fs::path io = temp("cli_io"), o = io / "out", e = io / "err";
  const int status = std::system((std::string(IMDIAL_BINARY) + " " + args + " >" + o.string() + " 2>" + e.string()).c_str());
  return {WEXITSTATUS(status), *read_input(o, "a file"), *read_input(e, "a file")};
}

TEST(Labels, ObjectsFromLabelsMatchTheRender) {
  const RenderedScene r = render_scene(*preset_scene("clutter"));
  auto objs = labelled_objects(r.cloud);
  ASSERT_EQ(objs.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(objs[k].object, 2 + k);
    EXPECT_EQ(objs[k].box, r.objects[k].box);
    EXPECT_LT((objs[k].centroid - r.objects[k].visible_centroid).norm(), 0.003);  // noise only
  }
}

TEST(Replay, OneCloudAndBox) {
  const fs::path d = temp("one");
  const RenderedScene r = write_preset(d, "single");
  ReplayOptions o;
  o.cloud = d / "scene.pcd";
  o.box = r.objects[0].box;
  o.output = d / "grasps.jsonl";
  o.viz_dir = d / "viz";
  auto s = run_replay(o);
  ASSERT_TRUE(s.ok()) << s.error().str();
  EXPECT_EQ(s->episodes, 1u);
  EXPECT_EQ(s->graspable, 1u);
  auto text = read_input(o.output, "a file");
  EXPECT_NE(text->find("\"id\":\"scene\""), std::string::npos);
  EXPECT_NE(text->find("\"failure\":\"none\""), std::string::npos);
  EXPECT_NE(text->find("\"grasp_point\":["), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "viz" / "scene.png"));
  EXPECT_TRUE(fs::exists(d / "viz" / "scene-top.png"));
}

TEST(Replay, EpisodesWithDatasetReportBadLines) {
  const fs::path d = temp("episodes");
  const RenderedScene r = write_preset(d, "clutter");
  Record rec;
  rec.id = "syn-0";
  rec.split = Split::kVal;
  rec.image = ImageRef{"color.png", 640, 480, ""};
  rec.cloud = CloudRef{"scene.pcd", CloudFormat::kPcd, std::nullopt, std::nullopt};
  for (const auto& o : r.objects) rec.regions.push_back(Region{o.box, o.name, std::nullopt});
  rec.utterance = "I am thirsty";
  rec.candidates = {0, 1, 2};
  rec.target = 2;
  Record rec2 = rec;
  rec2.id = "syn-1";
  rec2.cloud = CloudRef{"depth.png", CloudFormat::kDepth16Png, kD435Intrinsics, 0.001};
  ASSERT_TRUE(write_imdial_file(d / "data.imdial.jsonl", {rec, rec2}).ok());
  const auto& b = r.objects[0].box;
  const std::string box = "[" + std::to_string(b.x1) + "," + std::to_string(b.y1) + "," + std::to_string(b.x2) + "," + std::to_string(b.y2) + "]";
  ASSERT_TRUE(write_file_atomically(d / "traces.jsonl",
                                    "{\"id\":\"syn-0\",\"box\":" + box + ",\"method\":\"prograsp\"}\n"
                                    "{\"id\":\"syn-1\",\"box\":" + box + "}\n"
                                    "{\"id\":\"syn-0\",\"box\":null}\n"
                                    "{\"id\":\"nope\",\"box\":" + box + "}\n"
                                    "{\"id\":\"syn-0\",\"box\":[1,2]}\n"
                                    "not json\n").ok());
  ReplayOptions o;
  o.episodes = d / "traces.jsonl";
  o.dataset = d / "data.imdial.jsonl";
  o.output = d / "grasps.jsonl";
  auto s = run_replay(o);
  ASSERT_TRUE(s.ok()) << s.error().str();
  EXPECT_EQ(s->episodes, 3u);
  EXPECT_EQ(s->graspable, 2u);
  ASSERT_EQ(s->errors.size(), 3u);
  EXPECT_EQ(s->errors[0].str(), (d / "traces.jsonl").string() + ":5: box: expected 4 numbers [x1, y1, x2, y2], got 2");
  EXPECT_EQ(s->errors[1].line, 6);
  EXPECT_EQ(s->errors[2].str(), (d / "traces.jsonl").string() + ":4: id: 'nope' is not a record of " + (d / "data.imdial.jsonl").string());
  auto text = *read_input(o.output, "a file");
  EXPECT_NE(text.find("\"failure\":\"no_box\""), std::string::npos);
}

TEST(Replay, OptionsCheck) {
  ReplayOptions o;
  EXPECT_EQ(run_replay(o).error().str(), "episodes: give EPISODES (with --dataset) or --cloud X.pcd --box x1,y1,x2,y2");
  o.cloud = "x.pcd";
  EXPECT_EQ(run_replay(o).error().str(), "--box: --cloud needs --box x1,y1,x2,y2");
}

TEST(ReplayBench, OursBeatsThePaperRuleOnClutter) {
  const fs::path d = temp("bench");
  write_preset(d / "a", "clutter", 1);
  write_preset(d / "b", "stacked", 2);
  fs::copy_file(d / "a" / "scene.pcd", d / "clutter.pcd");
  fs::copy_file(d / "b" / "scene.pcd", d / "stacked.pcd");
  BenchOptions o;
  o.dir = d;
  auto rep = run_replay_bench(o);
  ASSERT_TRUE(rep.ok()) << rep.error().str();
  ASSERT_EQ(rep->rows.size(), 5u);
  double paper = 0, ours = 0;
  for (const auto& row : rep->rows) paper += row.paper.centroid_error_mm, ours += row.ours.centroid_error_mm;
  EXPECT_LT(ours, paper);
  const std::string table = format_bench_table(*rep);
  EXPECT_NE(table.find("| clutter.pcd | 3 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| **all** | 5 |"), std::string::npos) << table;
}

// The accuracy reported in grasp/README.md, on the 12 real mOSD scenes bundled in the repo: the
// full OG within 2 cm of every object's labelled centroid, the paper's rule on 6 of 30.
TEST(ReplayBench, RealScenesGiveTheReportedAccuracy) {
  BenchOptions o;
  o.dir = fs::path(IMDIAL_SOURCE_DIR) / "data" / "sample" / "scenes";
  auto rep = run_replay_bench(o);
  ASSERT_TRUE(rep.ok()) << rep.error().str();
  ASSERT_TRUE(rep->errors.empty()) << rep->errors[0].str();
  ASSERT_EQ(rep->rows.size(), 30u);
  std::size_t ours = 0, paper = 0;
  std::vector<double> errors;
  for (const auto& row : rep->rows) {
    ours += row.ours.success;
    paper += row.paper.success;
    errors.push_back(row.ours.centroid_error_mm);
  }
  EXPECT_EQ(ours, 30u);
  EXPECT_EQ(paper, 6u);
  EXPECT_LT(median(errors), 5.0);
  const std::string table = format_bench_table(*rep);
  EXPECT_NE(table.find("| **all** | 30 | 50.7 | 47.9 | 6/30 |"), std::string::npos) << table;
  EXPECT_NE(table.find("Per box (30 boxes, one thread;"), std::string::npos) << table;
}

// grasp/README.md, "Tuning and held-out scenes": the parameters are the middle of the tuning
// scenes' plateau (bench/grasp/tune_og.py); the held-out scenes were never used to choose them.
TEST(ReplayBench, HeldOutScenesGiveTheReportedAccuracy) {
  auto successes = [](std::vector<std::string> scenes) {
    BenchOptions o;
    o.dir = fs::path(IMDIAL_SOURCE_DIR) / "data" / "sample" / "scenes";
    o.scenes = std::move(scenes);
    auto rep = run_replay_bench(o);
    EXPECT_TRUE(rep.ok()) << rep.error().str();
    std::array<std::size_t, 3> n{};  // objects, ours, paper
    if (!rep.ok()) return n;
    for (const auto& row : rep->rows) n = {n[0] + 1, n[1] + row.ours.success, n[2] + row.paper.success};
    return n;
  };
  const auto tuning = successes({"learn0.pcd", "learn8.pcd", "learn17.pcd", "learn25.pcd", "learn33.pcd", "learn40.pcd"});
  EXPECT_EQ(tuning, (std::array<std::size_t, 3>{16, 16, 2}));
  const auto held_out = successes({"learn3.pcd", "learn12.pcd", "learn20.pcd", "learn28.pcd", "learn36.pcd", "learn44.pcd"});
  EXPECT_EQ(held_out, (std::array<std::size_t, 3>{14, 14, 4}));
}

TEST(ReplayBench, ScenesNamesASetInItsOrderAndRefusesNamesNotInTheFolder) {
  BenchOptions o;
  o.dir = fs::path(IMDIAL_SOURCE_DIR) / "data" / "sample" / "scenes";
  o.scenes = {"learn12.pcd", "learn3.pcd"};
  auto rep = run_replay_bench(o);
  ASSERT_TRUE(rep.ok()) << rep.error().str();
  ASSERT_EQ(rep->rows.size(), 4u);  // two objects each
  EXPECT_EQ(rep->rows.front().file, "learn12.pcd");
  EXPECT_EQ(rep->rows.back().file, "learn3.pcd");

  o.scenes = {"learn3.pcd", "learn99.pcd"};
  auto missing = run_replay_bench(o);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().field, "--scenes");
  EXPECT_NE(missing.error().message.find("'learn99.pcd' is not a .pcd file of this folder"), std::string::npos)
      << missing.error().str();
  o.scenes = {"learn3.pcd", "learn3.pcd"};
  auto twice = run_replay_bench(o);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("named twice"), std::string::npos) << twice.error().str();
}

TEST(ReplayBench, QuantileIsTheNearestRank) {
  EXPECT_EQ(quantile({5, 1, 4, 2, 3}, 0.9), 5);
  EXPECT_EQ(quantile({5, 1, 4, 2, 3}, 0.5), 3);
  EXPECT_EQ(quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.9), 9);
  EXPECT_EQ(quantile({7}, 0), 7);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

TEST(ReplayBench, MedianIsTheMiddleOrTheMeanOfTheTwoMiddles) {
  EXPECT_EQ(median({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(median({51.4, 16.4}), 33.9);  // not the upper one (51.4)
  EXPECT_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(median({5, 5, 1, 9}), 5);
  EXPECT_EQ(median({7}), 7);
  EXPECT_TRUE(std::isnan(median({})));
}

TEST(ReplayBench, TableMediansOfTwoObjectsAreTheirMeanAndNoneIsADash) {
  auto row = [](const char* file, double paper_mm, double ours_mm) {
    BenchRow r;
    r.file = file;
    r.paper.centroid_error_mm = paper_mm;
    r.paper.success = paper_mm < 20;
    r.ours.centroid_error_mm = ours_mm;
    r.ours.success = ours_mm < 20;
    return r;
  };
  const double none = std::numeric_limits<double>::infinity();  // not localised
  BenchReport rep;
  rep.rows = {row("a.pcd", 10, 1), row("a.pcd", 40, 3), row("b.pcd", none, 2), row("b.pcd", none, 6), row("b.pcd", none, 4)};
  const std::string table = format_bench_table(rep);
  EXPECT_NE(table.find("| a.pcd | 2 | 25.0 | 25.0 | 1/2 | 0.0 | 0.0 | 2.0 | 2.0 | 2/2 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| b.pcd | 3 | - | - | 0/3 | 0.0 | 0.0 | 4.0 | 4.0 | 3/3 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| **all** | 5 | 25.0 | 25.0 | 1/5 | 0.0 | 0.0 | 3.2 | 3.0 | 5/5 |"), std::string::npos) << table;
}

TEST(Cli, ReplayOneCloud) {
  const fs::path d = temp("cli_one");
  const RenderedScene r = write_preset(d, "single");
  CliRun x = run("replay --cloud " + (d / "scene.pcd").string() + " --box " + to_string(r.objects[0].box));
  EXPECT_EQ(x.code, 0) << x.err;
  EXPECT_NE(x.out.find("\"failure\":\"none\""), std::string::npos) << x.out;
}

TEST(Cli, ReplayBadPcdIsOneLineAndExit2) {
  const fs::path d = temp("cli_bad");
  ASSERT_TRUE(write_file_atomically(d / "bad.pcd", "").ok());
  CliRun x = run("replay --cloud " + (d / "bad.pcd").string() + " --box 1,2,3,4");
  EXPECT_EQ(x.code, 2);
  EXPECT_EQ(x.err, "imdial: " + (d / "bad.pcd").string() + ": header: empty file\n");
}

TEST(Cli, SynthThenReplayBench) {
  const fs::path d = temp("cli_synth");
  CliRun s = run("synth --preset clutter -o " + (d / "scene").string());
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_NE(s.out.find("target label 20"), std::string::npos) << s.out;
  fs::create_directories(d / "bench");
  fs::copy_file(d / "scene" / "scene.pcd", d / "bench" / "c.pcd");
  CliRun b = run("replay-bench " + (d / "bench").string());
  EXPECT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.out.find("| c.pcd | 3 |"), std::string::npos) << b.out;
  CliRun bad = run("synth --mesh /usr/share/assimp/models/invalid/empty.obj -o " + (d / "x").string());
  if (fs::exists("/usr/share/assimp/models")) {
    EXPECT_EQ(bad.code, 2) << bad.err;
  }
}

}  // namespace
}  // namespace imdial::grasp
