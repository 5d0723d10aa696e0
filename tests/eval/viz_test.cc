// The --viz pages: the images (size, caption band, box colours) and the index, failures first.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fixtures.h"
#include "imdial/formats/input_file.h"
#include "imdial/eval/evaluate.h"
#include "imdial/eval/viz.h"
#include "imdial/formats/atomic_file.h"
#include "support/pixels.h"

namespace imdial::eval {
namespace {

using testing::make_prediction;
using testing::make_record;
using testing::TempDir;

using imdial::testing::count_colour;

TEST(Viz, ImagesAndIndexFailuresFirst) {
  TempDir dir;
  // A grey 640x480 scene beside the dataset file.
  std::filesystem::create_directories(dir / "data/images");
  cv::Mat scene(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  ASSERT_TRUE(cv::imwrite((dir / "data/images/scene.png").string(), scene));
  const Box t{100, 100, 300, 300};
  std::vector<Record> recs = {make_record("hit-1", Split::kVal, t, "cup", {{400, 50, 500, 150}}),
                              make_record("miss-1", Split::kTestSeen, t), make_record("gone", Split::kTestSeen, t)};
  Prediction hit = make_prediction("hit-1", t);
  Prediction miss = make_prediction("miss-1", Box{350, 300, 600, 450});
  miss.rounds = {{Box{350, 300, 600, 450}, {Box{350, 300, 600, 450}, t}, "is it the bowl?", "no, the cup"}};
  std::vector<Prediction> preds = {hit, miss};
  EvalResult r = evaluate(recs, preds, {});
  ASSERT_TRUE(r.report);
  ASSERT_EQ(r.report->missing.size(), 1u);
  VizOptions v;
  v.dir = dir / "viz";
  v.dataset_file = dir / "data/val.imdial.jsonl";
  auto s = write_viz(recs, preds, *r.report, v);
  ASSERT_TRUE(s.ok()) << s.error().str();
  EXPECT_EQ(s->images, 3u);
  EXPECT_EQ(s->failures, 2u);

  cv::Mat img = cv::imread((dir / "viz/m/miss-1.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 640);
  EXPECT_GT(img.rows, 480 + 60);  // caption band with the dialogue
  EXPECT_GT(count_colour(img, {40, 200, 40}, 30), 1500);  // the target, green, 3 px
  EXPECT_GT(count_colour(img, {30, 30, 230}, 30), 1000);  // the prediction, red
  cv::Mat gray;
  cv::cvtColor(img(cv::Rect(0, 481, img.cols, img.rows - 481)), gray, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(gray < 128), 300);  // caption text
  cv::Mat hit_img = cv::imread((dir / "viz/m/hit-1.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(hit_img.empty());

  auto html = read_input(dir / "viz/index.html", "a file");
  ASSERT_TRUE(html.ok());
  const auto p_miss = html->find("m/miss-1.png"), p_gone = html->find("m/gone.png"), p_hit = html->find("m/hit-1.png");
  ASSERT_NE(p_miss, std::string::npos);
  ASSERT_NE(p_gone, std::string::npos);
  ASSERT_NE(p_hit, std::string::npos);
  EXPECT_LT(p_gone, p_hit);
  EXPECT_LT(p_miss, p_hit);
  EXPECT_NE(html->find("3 dialogues, 2 failures"), std::string::npos);
  EXPECT_NE(html->find(">missing<"), std::string::npos);
}

TEST(Viz, MissingImageIsAnErrorNamingTheRecord) {
  TempDir dir;
  const Box t{0, 0, 10, 10};
  std::vector<Record> recs = {make_record("a", Split::kVal, t)};
  std::vector<Prediction> preds = {make_prediction("a", t)};
  EvalResult r = evaluate(recs, preds, {});
  VizOptions v;
  v.dir = dir / "viz";
  v.dataset_file = dir / "nowhere/val.jsonl";
  auto s = write_viz(recs, preds, *r.report, v);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().str().find("record 'a': image 'images/scene.png' not found at"), std::string::npos) << s.error().str();
  EXPECT_NE(s.error().str().find("nowhere/images/scene.png"), std::string::npos) << s.error().str();
}

}  // namespace
}  // namespace imdial::eval
