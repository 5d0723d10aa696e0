#include "imdial/converters/prograsp_json.h"

#include <gtest/gtest.h>

#include <sstream>

#include "imdial/formats/image.h"
#include "support/test_support.h"

namespace imdial::converters {
namespace {

const std::string kExample = std::string(IMDIAL_SOURCE_DIR) + "/data/examples/prograsp_val.json";

LoadedDataset read_text(const std::string& text, const FormatContext& ctx = {}) {
  std::istringstream in(text);
  return read_prograsp_json(in, "p.json", ctx);
}

TEST(Prograsp, ReadsTheExampleIntoIMDial) {
  FormatContext ctx;
  ctx.split = Split::kVal;
  ctx.images_dir = std::string(IMDIAL_SOURCE_DIR) + "/data/examples/images";
  ctx.output_path = std::string(IMDIAL_SOURCE_DIR) + "/data/examples/val.imdial.jsonl";
  std::istringstream in(testing::slurp(kExample));
  LoadedDataset d = read_prograsp_json(in, kExample, ctx);
  ASSERT_TRUE(d.ok()) << d.errors[0].str();
  ASSERT_EQ(d.records.size(), 3u);
  const Record& r = d.records[1];
  EXPECT_EQ(r.id, "val-1");
  EXPECT_EQ(r.split, Split::kVal);
  EXPECT_EQ(r.utterance, "I want something sweet for breakfast");
  ASSERT_EQ(r.regions.size(), 2u);
  EXPECT_EQ(r.regions[1].box, (Box{500.5, 240.25, 600, 330}));
  EXPECT_EQ(r.candidates, (std::vector<int>{0, 1}));
  EXPECT_EQ(r.target, 1);
  ASSERT_EQ(r.rounds.size(), 1u);
  EXPECT_EQ(r.rounds[0].ask, 0);
  EXPECT_EQ(r.rounds[0].answer, "No, I want the honey jar.");
  EXPECT_EQ(r.rounds[0].candidates, (std::vector<int>{1}));
  EXPECT_EQ(r.image.file, "images/kitchen_0001.png");
  EXPECT_EQ(r.image.width, 640);
  auto info = read_image_info(ctx.images_dir / "kitchen_0001.png");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(r.image.sha256, info->sha256);
  EXPECT_EQ(d.records[2].rounds[0].question, "Are you looking for the \"notebook\"?");
}

TEST(Prograsp, RoundTripIsByteIdenticalForPythonStyleFiles) {
  const std::string text = testing::slurp(kExample);
  LoadedDataset d = read_text(text);
  ASSERT_TRUE(d.ok());
  std::ostringstream out;
  ConvertStats stats;
  ASSERT_TRUE(write_prograsp_json(out, d.records, {}, stats).ok());
  EXPECT_EQ(out.str(), text);
  EXPECT_TRUE(stats.warnings.empty());
}

TEST(Prograsp, TestSplitsWithoutQuestionsHaveNoRounds) {
  LoadedDataset d = read_text(R"([{"instruction": "I am hungry", "bbox_cands": [[1, 2, 3, 4]], "gt_bbox": 0, "image_name": "a.png"},
                                  {"instruction": "x", "bbox_cands": [[1, 2, 3, 4]], "gt_bbox": 0, "question1": "", "answer1": "", "image_name": "a.png"}])");
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d.records[0].rounds.empty());
  EXPECT_TRUE(d.records[1].rounds.empty());
  EXPECT_EQ(d.records[0].image.width, 640);  // the assumed size without --images
  EXPECT_TRUE(d.records[0].image.sha256.empty());
  std::ostringstream out;
  ConvertStats stats;
  ASSERT_TRUE(write_prograsp_json(out, {d.records[0]}, {}, stats).ok());
  EXPECT_EQ(out.str(), "[{\"instruction\": \"I am hungry\", \"bbox_cands\": [[1, 2, 3, 4]], \"gt_bbox\": 0, \"image_name\": \"a.png\"}]\n");
}

TEST(Prograsp, WriterPutsTheAskedRegionFirstAndAppendsAnOutsideTarget) {
  Record r;
  r.id = "x";
  r.image = {"imgs/a.png", 640, 480, ""};
  r.regions = {{{0, 0, 10, 10}, "", {}}, {{20, 0, 30, 10}, "", {}}, {{40, 0, 50, 10}, "", {}}};
  r.candidates = {0, 1};
  r.rounds = {{1, "q?", "no", {2}}};
  r.target = 2;
  std::ostringstream out;
  ConvertStats stats;
  ASSERT_TRUE(write_prograsp_json(out, {r}, {}, stats).ok());
  EXPECT_EQ(out.str(),
            "[{\"instruction\": \"\", \"bbox_cands\": [[20, 0, 30, 10], [0, 0, 10, 10], [40, 0, 50, 10]], "
            "\"gt_bbox\": 2, \"question1\": \"q?\", \"answer1\": \"no\", \"image_name\": \"a.png\"}]\n");
  ASSERT_EQ(stats.warnings.size(), 1u);
  EXPECT_EQ(stats.warnings[0], "x: target is not in R_0; appended to bbox_cands");
}

TEST(Prograsp, ErrorsNameTheElementAndField) {
  auto first_error = [](const std::string& text) {
    LoadedDataset d = read_text(text);
    return d.errors.empty() ? std::string("ok") : d.errors[0].str();
  };
  EXPECT_EQ(first_error(R"([{"instruction": "a", "bbox_cands": [[1, 2, 3, 4]], "gt_bbox": 1, "image_name": "a.png"}])"),
            "p.json: [0].gt_bbox: index 1 out of range (1 bbox_cands)");
  EXPECT_EQ(first_error(R"([{"instruction": "a", "bbox_cands": [[1, 2, 3]], "gt_bbox": 0, "image_name": "a.png"}])"),
            "p.json: [0].bbox_cands[0]: expected 4 numbers [x1, y1, x2, y2], got 3");
  EXPECT_EQ(first_error(R"([{"instruction": "a", "bbox_cands": [], "gt_bbox": 0, "question1": "q", "image_name": "a.png"}])"),
            "p.json: [0].gt_bbox: index 0 out of range (0 bbox_cands)");
  EXPECT_EQ(first_error(R"([{"instruction": "a", "bbox_cands": [[1, 2, 3, 4]], "gt_bbox": 0, "question1": "q", "image_name": "a.png"}])"),
            "p.json: [0].answer1: empty or missing while the other half of the round is set");
  EXPECT_EQ(first_error(R"({"instruction": "a"})"), "p.json: expected a JSON list of dialogues, got an object");
  EXPECT_EQ(first_error(R"([{"instruction": "a", "bbox_cands": [[1, 2, 3, 4]], "gt_bbox": 0, "image": "a.png", "image_name": "a.png"}])"),
            "p.json: [0].image: unknown field");
  EXPECT_EQ(first_error("[{\"instruction\": \"a\",, }]").substr(0, 10), "p.json:@21");
}

TEST(Prograsp, EveryBadElementIsReportedAndGoodOnesKept) {
  LoadedDataset d = read_text(R"([{"instruction": "a", "bbox_cands": [[1, 2, 3, 4]], "gt_bbox": 3, "image_name": "a.png"},
     {"instruction": "b", "bbox_cands": [[1, 2, 3, 4]], "gt_bbox": 0, "image_name": "b.png"},
     {"instruction": 5, "bbox_cands": [[1, 2, 3, 4]], "gt_bbox": 0, "image_name": "c.png"}])");
  ASSERT_EQ(d.errors.size(), 2u);
  EXPECT_EQ(d.errors[1].str(), "p.json: [2].instruction: expected a string, got a number");
  ASSERT_EQ(d.records.size(), 1u);
  EXPECT_EQ(d.records[0].utterance, "b");
}

TEST(Prograsp, MissingImageIsAnErrorWithImagesGiven) {
  testing::TempDir dir;
  FormatContext ctx;
  ctx.images_dir = dir.path();
  LoadedDataset d = read_text(R"([{"instruction": "a", "bbox_cands": [[1, 2, 3, 4]], "gt_bbox": 0, "image_name": "nope.png"}])", ctx);
  ASSERT_EQ(d.errors.size(), 1u);
  EXPECT_EQ(d.errors[0].field, "[0].image_name");
  EXPECT_NE(d.errors[0].message.find("no such file"), std::string::npos);
}

}  // namespace
}  // namespace imdial::converters
