// The README's main job (scripts/demo.sh) on the bundled sample, checked stage by stage so that
// the demo cannot silently rot.
#include <gtest/gtest.h>

#include <cstdlib>

#include <simdjson.h>

#include "imdial/formats/imdial_io.h"
#include "support/test_support.h"

namespace imdial {
namespace {

std::size_t count_lines(const std::filesystem::path& p) { return testing::lines_of(testing::slurp(p)).size(); }

TEST(Demo, TheSamplePipelineRunsAndEachStageOutputHolds) {
  testing::TempDir dir;
  const auto out = dir / "demo";
  const std::string cmd = "IMDIAL=" + testing::shell_quote(IMDIAL_BINARY) + " bash " +
                          testing::shell_quote(std::string(IMDIAL_SOURCE_DIR) + "/scripts/demo.sh") + " " +
                          testing::shell_quote(out.string()) + " >" + testing::shell_quote((dir / "log").string()) +
                          " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::slurp(dir / "log");

  // 1. ingest: every dialogue of the export, nothing skipped.
  LoadedDataset sample = read_imdial_file(out / "sample.imdial.jsonl");
  ASSERT_TRUE(sample.ok());
  EXPECT_EQ(sample.records.size(), 50u);
  for (const Record& r : sample.records) {  // each record names its scene's cloud, which exists
    ASSERT_TRUE(r.cloud.has_value()) << r.id;
    EXPECT_TRUE(std::filesystem::is_regular_file(resolve_relative(out / "sample.imdial.jsonl", r.cloud->file))) << r.id;
  }
  // 2. validate: clean.
  EXPECT_NE(testing::slurp(out / "validation.json").find("\"errors\":0"), std::string::npos)
      << testing::slurp(out / "validation.json");
  // 3. split: three splits, nothing lost, the held-out category only in test-unseen.
  LoadedDataset train = read_imdial_file(out / "splits" / "train.imdial.jsonl");
  LoadedDataset val = read_imdial_file(out / "splits" / "val.imdial.jsonl");
  LoadedDataset unseen = read_imdial_file(out / "splits" / "test-unseen.imdial.jsonl");
  ASSERT_TRUE(train.ok() && val.ok() && unseen.ok());
  EXPECT_EQ(train.records.size() + val.records.size() + unseen.records.size(), 50u);
  EXPECT_GT(unseen.records.size(), 0u);
  for (const Record& r : unseen.records) EXPECT_EQ(r.regions.at(r.target).category, "tea box");
  for (const Record& r : train.records) EXPECT_NE(r.regions.at(r.target).category, "tea box");
  // 4. export: VG has one row per round 0..N of every train dialogue, Q-gen and A-int one per round.
  EXPECT_EQ(count_lines(out / "train-files" / "train_vg.tsv"), 2 * train.records.size());
  EXPECT_EQ(count_lines(out / "train-files" / "train_questioner.tsv"), train.records.size());
  EXPECT_EQ(count_lines(out / "train-files" / "train_answerer.tsv"), train.records.size());
  // 5-6. a model, and one trace per evaluated dialogue for each method.
  EXPECT_TRUE(std::filesystem::exists(out / "baseline.json"));
  const std::size_t evaluated = val.records.size() + unseen.records.size();
  EXPECT_EQ(count_lines(out / "traces-prograsp.jsonl"), evaluated);
  EXPECT_EQ(count_lines(out / "traces-silent.jsonl"), evaluated);
  // 7. the table names both methods with counts.
  const std::string table = testing::slurp(out / "eval.md");
  EXPECT_NE(table.find("| prograsp"), std::string::npos);
  EXPECT_NE(table.find("| silent"), std::string::npos);
  EXPECT_NE(table.find("/" + std::to_string(evaluated) + " "), std::string::npos);
  // 8. one grasp per PROGrasp trace, from the record's cloud: a 3D target or a named failure.
  const auto grasps = testing::lines_of(testing::slurp(out / "grasps.jsonl"));
  EXPECT_EQ(grasps.size(), evaluated);
  std::size_t graspable = 0;
  for (const auto& g : grasps) {
    EXPECT_NE(g.find("\"failure\":"), std::string::npos) << g;
    graspable += g.find("\"failure\":\"none\"") != std::string::npos && g.find("\"centroid\":[") != std::string::npos;
  }
  EXPECT_GT(graspable, evaluated / 2);
  // 8b. the same episodes with the paper's rule: every line says which rule ran, the paper's target
  // is its mean (grasp_point = centroid), and it is not the full pipeline's.
  const auto paper = testing::lines_of(testing::slurp(out / "grasps-paper.jsonl"));
  ASSERT_EQ(paper.size(), grasps.size());
  simdjson::dom::parser parser_full, parser_paper;
  std::size_t localised = 0, moved = 0;
  for (std::size_t i = 0; i < paper.size(); ++i) {
    simdjson::dom::element f = parser_full.parse(grasps[i]), p = parser_paper.parse(paper[i]);
    EXPECT_EQ(std::string_view(f["og"]), std::string_view("full")) << grasps[i];
    EXPECT_EQ(std::string_view(p["og"]), std::string_view("paper")) << paper[i];
    EXPECT_EQ(std::string_view(p["id"]), std::string_view(f["id"])) << paper[i];
    EXPECT_TRUE(p["failure"].is_string()) << paper[i];
    if (!p["centroid"].is_array()) continue;
    ++localised;
    EXPECT_EQ(simdjson::to_string(p["centroid"]), simdjson::to_string(p["grasp_point"])) << paper[i];
    if (f["centroid"].is_array()) moved += simdjson::to_string(p["centroid"]) != simdjson::to_string(f["centroid"]);
  }
  EXPECT_GT(localised, evaluated / 2);
  EXPECT_GT(moved, 0u);
  // 9. grasp replay over all 30 labelled objects of the 12 scenes.
  EXPECT_NE(testing::slurp(out / "replay-bench.md").find("| **all** | 30 |"), std::string::npos);
}

}  // namespace
}  // namespace imdial
