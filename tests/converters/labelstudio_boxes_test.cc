// The generic boxes layer (`imdial labelstudio boxes`) on real third-party exports and ours.
#include "imdial/converters/labelstudio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "imdial/converters/dataset_formats.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/formats/hash.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/input_file.h"
#include "labelstudio_fixtures.h"
#include "support/test_support.h"

namespace imdial::converters {
namespace {

using namespace imdial::converters::testing;  // the fixtures, fs, TempDir, slurp, spit

// ------------------------------------------------------------------ the generic boxes layer

std::vector<LabelStudioRect> boxes_of(const fs::path& p, bool predictions = false, BoxesReport* out = nullptr) {
  BoxesOptions o;
  o.input = p;
  o.include_predictions = predictions;
  std::vector<LabelStudioRect> rects;
  BoxesReport r = labelstudio_boxes(o, [&](const LabelStudioRect& x) { rects.push_back(x); });
  EXPECT_TRUE(r.errors.empty()) << r.errors[0].str();
  if (out) *out = r;
  return rects;
}

TEST(LabelStudioBoxes, ThirdPartyRectanglesInPixelsAsCocoDoes) {
  BoxesReport rep;
  auto rects = boxes_of(kData / "rectangles.json", false, &rep);
  EXPECT_EQ(rep.tasks, 2u);
  ASSERT_EQ(rects.size(), 6u);  // 2 tasks, 3 annotations
  const LabelStudioRect& r = rects[0];
  EXPECT_EQ(r.task, "1");
  EXPECT_EQ(r.annotation, "1");
  EXPECT_EQ(r.region, "C7oHaRDVVC");
  EXPECT_EQ(r.labels, (std::vector<std::string>{"parasites"}));
  EXPECT_EQ(r.image, (Size{2800, 2800}));
  // COCO's convention: x * W / 100, unrounded (computed by hand from the export's numbers).
  EXPECT_DOUBLE_EQ(r.box.x1, 1040.4371584699454);
  EXPECT_DOUBLE_EQ(r.box.x2, 1157.7413479052825);
  EXPECT_EQ(r.rotation, 0);
  EXPECT_EQ(rects[2].annotation, "2");  // the second annotator's boxes follow
}

TEST(LabelStudioBoxes, ThirdPartyRotatedRectanglesRotateInPixelSpace) {
  auto rects = boxes_of(kData / "rotated-rectangles.json");
  ASSERT_EQ(rects.size(), 25u);
  const LabelStudioRect& r = rects[0];
  EXPECT_EQ(r.task, "10959");
  EXPECT_EQ(r.region, "veUGPaahTw");
  EXPECT_NEAR(r.rotation, 328.33240366032834, 1e-12);
  EXPECT_EQ(r.image, (Size{597, 768}));
  // Corners turned about (x, y) in pixels (YOLO_OBB's convention), enclosing box computed independently.
  EXPECT_NEAR(r.box.x1, 62.90628858648699, 1e-9);
  EXPECT_NEAR(r.box.y1, 551.3107868016946, 1e-9);
  EXPECT_NEAR(r.box.x2, 192.4682536492124, 1e-9);
  EXPECT_NEAR(r.box.y2, 664.1612753341458, 1e-9);
  EXPECT_NEAR(r.x, 10.537066764905694 * 597 / 100, 1e-9);
  for (const auto& x : rects) EXPECT_TRUE(x.box.proper());
}

TEST(LabelStudioBoxes, PolygonsAreCountedNotPrinted) {
  BoxesReport rep;
  auto rects = boxes_of(kData / "json-min.json", false, &rep);
  EXPECT_TRUE(rects.empty());
  EXPECT_EQ(rep.other_regions.at("polygonlabels"), 1u);
}

TEST(LabelStudioBoxes, PolygonsAsTheirEnclosingBoxWhenAsked) {
  BoxesOptions o;
  o.input = kData / "json-min.json";
  o.polygons_as_boxes = true;
  std::vector<LabelStudioRect> rects;
  BoxesReport rep = labelstudio_boxes(o, [&](const LabelStudioRect& x) { rects.push_back(x); });
  ASSERT_TRUE(rep.errors.empty()) << rep.errors[0].str();
  ASSERT_EQ(rects.size(), 1u);
  EXPECT_EQ(rep.polygons, 1u);
  EXPECT_TRUE(rep.other_regions.empty());
  EXPECT_TRUE(rects[0].polygon);
  EXPECT_EQ(rects[0].labels, (std::vector<std::string>{"Airplane"}));
  // The three points' extremes in percent of the 128x128 image, by hand: x 42.539..-56.190..,
  // y 48.253..-60.317.. (x * 128 / 100).
  EXPECT_DOUBLE_EQ(rects[0].box.x1, 42.53968253968254 * 1.28);
  EXPECT_DOUBLE_EQ(rects[0].box.y1, 48.25396825396825 * 1.28);
  EXPECT_DOUBLE_EQ(rects[0].box.x2, 56.19047619047619 * 1.28);
  EXPECT_DOUBLE_EQ(rects[0].box.y2, 60.317460317460316 * 1.28);
  EXPECT_EQ(rects[0].image_ref, "/data/upload/29/example.png");
}

// Rectangles without original_width/height take the decoded size of their image under --images,
// found as the ingest finds images (here a gs:// reference, and "/image1" without an extension).
TEST(LabelStudioBoxes, SizesFromTheImagesUnderTheImagesFolder) {
  BoxesOptions o;
  o.input = kData / "imdial-export.json";
  o.images_dir = fs::path(IMDIAL_SOURCE_DIR) / "data" / "examples" / "images";
  std::vector<LabelStudioRect> rects;
  BoxesReport rep = labelstudio_boxes(o, [&](const LabelStudioRect& x) { rects.push_back(x); });
  ASSERT_TRUE(rep.errors.empty()) << rep.errors[0].str();
  EXPECT_EQ(rep.without_size, 0u);
  const cv::Mat desk = cv::imread((o.images_dir / "desk_0002.png").string());
  std::size_t from_image = 0;
  for (const auto& r : rects)
    if (r.task == "20") {
      EXPECT_EQ(r.image_ref, "gs://imdial-bucket/desk_0002.png");
      EXPECT_EQ(r.image, (Size{desk.cols, desk.rows}));
      ++from_image;
    }
  EXPECT_EQ(from_image, 3u);

  TempDir tmp;
  const std::string api = R"([{"id": 1, "data": {"image": "/image1"}, "annotations": [{"id": 2, "result": [)"
                          R"({"id": "a", "type": "rectanglelabels", "from_name": "label", "to_name": "image",)"
                          R"("value": {"x": 50, "y": 25, "width": 10, "height": 10, "rectanglelabels": ["x"]}}]}]}])";
  rects.clear();
  o.images_dir = tmp.path();
  rep = labelstudio_boxes_text(api, "api.json", o, [&](const LabelStudioRect& x) { rects.push_back(x); });
  ASSERT_EQ(rep.errors.size(), 1u);
  EXPECT_EQ(rep.errors[0].str(), "api.json:@1: task 1: annotation 2: region a: image '/image1' not found under --images "
                                 "(tried /image1, " + (tmp / "image1").string() + ", " + (tmp / "image1.png").string() + ", " +
                                     (tmp / "image1.jpg").string() + ", " + (tmp / "image1.jpeg").string() + ")");
  EXPECT_TRUE(rects.empty());
  ASSERT_TRUE(cv::imwrite((tmp / "image1.png").string(), cv::Mat(300, 200, CV_8UC3, cv::Scalar(0, 0, 0))));
  rep = labelstudio_boxes_text(api, "api.json", o, [&](const LabelStudioRect& x) { rects.push_back(x); });
  ASSERT_TRUE(rep.errors.empty()) << rep.errors[0].str();
  ASSERT_EQ(rects.size(), 1u);
  EXPECT_EQ(rects[0].image, (Size{200, 300}));
  EXPECT_EQ(rects[0].box, (Box{100, 75, 120, 105}));
}

TEST(LabelStudioBoxes, OurFixturesJsonMinAndPredictions) {
  BoxesReport rep;
  auto full = boxes_of(kData / "imdial-export.json", false, &rep);
  EXPECT_EQ(rep.without_size, 3u);  // task 20
  auto with_pred = boxes_of(kData / "imdial-export.json", true);
  EXPECT_EQ(with_pred.size(), full.size() + 1);
  auto min = boxes_of(kData / "imdial-export.min.json");
  ASSERT_FALSE(min.empty());
  EXPECT_EQ(min[0].from_name, "box");
  EXPECT_DOUBLE_EQ(min[0].box.x2, 200);
  const std::string line = format_labelstudio_rect(full[0]);
  EXPECT_EQ(line.rfind(R"({"task":"17","annotation":"40","region":"k3V9aQ0xZp","from_name":"box","labels":["R0_target"],)"
                       R"("box":[100,150,200,300],"rotation":0)",
                       0),
            0u)
      << line;
}

// Cancelled annotations: skipped by boxes as by the ingest (one reader exposes was_cancelled),
// listed with include_cancelled.
TEST(LabelStudioBoxes, CancelledAnnotationsAreSkippedAsTheIngestSkipsThem) {
  const std::string text = R"([{"id": 50, "data": {"image": "kitchen_0001.png"}, "annotations": [)"
                           R"({"id": 1, "was_cancelled": true, "result": [)" + rect("c", "R0_target", kGeom) + "]}," +
                           R"({"id": 2, "result": [)" + rect("k", "R0_target", kGeom) + "," + kUtt + "]}]}]";
  std::vector<std::string> listed;
  BoxesOptions o;
  o.input = "mem.json";
  auto collect = [&](const LabelStudioRect& r) { listed.push_back(r.annotation + "/" + r.region); };
  BoxesReport skipped = labelstudio_boxes_text(text, "mem.json", o, collect);
  ASSERT_TRUE(skipped.errors.empty()) << skipped.errors[0].str();
  EXPECT_EQ(listed, (std::vector<std::string>{"2/k"}));
  IngestReport ingest = ingest_labelstudio_text(text, "mem.json", options_for("mem.json"));
  ASSERT_EQ(ingest.records, 1u);
  EXPECT_EQ(ingest.skipped.at(0).reason, "cancelled annotation (was_cancelled)");
  listed.clear();
  o.include_cancelled = true;
  BoxesReport all = labelstudio_boxes_text(text, "mem.json", o, collect);
  EXPECT_EQ(listed, (std::vector<std::string>{"1/c", "2/k"}));
  EXPECT_EQ(all.rects, 2u);
  TempDir tmp;
  spit(tmp / "c.json", text);
  auto cli = imdial::testing::run_imdial({"labelstudio", "boxes", (tmp / "c.json").string()});
  EXPECT_EQ(imdial::testing::lines_of(cli.out).size(), 1u) << cli.out;
  auto cli_all = imdial::testing::run_imdial({"labelstudio", "boxes", (tmp / "c.json").string(), "--include-cancelled"});
  EXPECT_EQ(imdial::testing::lines_of(cli_all.out).size(), 2u) << cli_all.out;
  EXPECT_EQ(cli_all.exit_code, 0) << cli_all.err;
}

// An import file (what `imdial labelstudio tasks` writes: data and predictions, no annotations)
// is read as the ingest reads it: its predictions are listed with --predictions.
TEST(LabelStudioBoxes, ImportFilePredictionsAreListedWithThePredictionsFlag) {
  const std::string text = R"([{"data": {"image": "kitchen_0001.png"}, "predictions": [{"id": 4, "result": [)" +
                           rect("p", "R0_target", kGeom) + "]}]}]";
  BoxesOptions o;
  o.input = "mem.json";
  std::vector<LabelStudioRect> rects;
  auto collect = [&](const LabelStudioRect& r) { rects.push_back(r); };
  BoxesReport without = labelstudio_boxes_text(text, "mem.json", o, collect);
  ASSERT_EQ(without.errors.size(), 1u);  // nothing to list is an error, with the way to the predictions
  EXPECT_EQ(without.errors[0].str(), "mem.json: no rectangles in its 1 task (predictions are listed with --predictions)");
  EXPECT_TRUE(rects.empty());
  o.include_predictions = true;
  BoxesReport with = labelstudio_boxes_text(text, "mem.json", o, collect);
  ASSERT_TRUE(with.errors.empty()) << with.errors[0].str();
  ASSERT_EQ(rects.size(), 1u);
  EXPECT_TRUE(rects[0].prediction);
  EXPECT_EQ(rects[0].task, "#0");
  EXPECT_EQ(rects[0].annotation, "4");
}

// boxes reads a task through the ingest's reader: a malformed annotation is the same error.
TEST(LabelStudioBoxes, MalformedTasksAreReportedAsTheIngestReportsThem) {
  for (const std::string& results : {rect("t", "R0_target", R"("x":"10","y":10,"width":20,"height":20)"),
                                     std::string(R"("not an object")")}) {
    const std::string text = task_with(results);
    IngestReport ingest = ingest_labelstudio_text(text, "mem.json", options_for("mem.json"));
    ASSERT_EQ(ingest.errors.size(), 1u);
    BoxesOptions o;
    o.input = "mem.json";
    BoxesReport boxes = labelstudio_boxes_text(text, "mem.json", o, [](const LabelStudioRect&) {});
    ASSERT_EQ(boxes.errors.size(), 1u);
    EXPECT_EQ(boxes.errors[0].str(), ingest.errors[0].str());
  }
}

// Chunks of tasks are read on worker threads and listed in file order: the rectangles, the counts
// and the first error do not depend on the thread count, and a structural error after the first
// error is not reached (as in a sequential run).
TEST(LabelStudioBoxes, ThreadCountChangesNothing) {
  const std::string note(3000, 'n');
  std::string text = "[";
  for (int i = 0; i < 4000; ++i) {
    if (i) text += ",\n";
    std::string results = rect("t" + std::to_string(i), "R0_target", i % 7 ? kGeom : R"("x":30,"y":10,"width":-20,"height":20)");
    if (i % 5 == 0) results += R"(,{"id":"p","type":"polygonlabels","from_name":"box","to_name":"scene","value":{"points":[]}})";
    if (i == 3100) results = rect("t", "R0_target", R"("x":"10","y":10,"width":20,"height":20)");
    text += R"({"id": )" + std::to_string(i) + R"(, "data": {"note": ")" + note + R"("}, "annotations": [{"id": 1, "result": [)" +
            results + "]}]}";
  }
  text += "] garbage";
  ASSERT_GT(text.size(), std::size_t{8} << 20);  // three chunks or more
  TempDir tmp;
  spit(tmp / "big.json", text);
  std::vector<std::string> want;
  BoxesReport want_report;
  for (unsigned threads : {1u, 2u, 5u}) {
    BoxesOptions o;
    o.input = "big.json";
    o.threads = threads;
    std::vector<std::string> lines;
    BoxesReport r = labelstudio_boxes_text(text, "big.json", o, [&](const LabelStudioRect& x) {
      lines.push_back(format_labelstudio_rect(x));
    });
    ASSERT_EQ(r.errors.size(), 1u) << threads << " threads: " << r.errors.back().str();
    EXPECT_NE(r.errors[0].str().find("task 3100: annotation 1: result[0].value.x: expected a number"), std::string::npos)
        << r.errors[0].str();
    EXPECT_EQ(r.tasks, 3101u);
    EXPECT_EQ(lines.size(), 3100u);
    EXPECT_EQ(r.other_regions.at("polygonlabels"), 620u);
    if (threads == 1) {
      want = lines;
      want_report = r;
      continue;
    }
    EXPECT_EQ(lines, want) << threads << " threads";
    EXPECT_EQ(r.errors[0].str(), want_report.errors[0].str());
  }
  // The command's path: the same lines, formatted on the workers, from the file.
  std::string joined;
  for (const std::string& l : want) joined += l + "\n";
  for (unsigned threads : {1u, 2u, 5u}) {
    BoxesOptions o;
    o.input = tmp / "big.json";
    o.threads = threads;
    std::string written;
    BoxesReport r = labelstudio_boxes_lines(o, [&](std::string_view s) { written += s; });
    EXPECT_EQ(written, joined) << threads << " threads";
    EXPECT_EQ(r.rects, want.size());
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].message, want_report.errors[0].message);
  }
}

}  // namespace
}  // namespace imdial::converters
