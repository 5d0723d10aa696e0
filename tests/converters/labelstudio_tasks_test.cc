// Tasks back out (`imdial labelstudio tasks`): the ingest(tasks(D)) round trip, and the binary.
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

// ------------------------------------------------------------------ tasks back out, round trip

TEST(LabelStudioTasks, IngestOfTasksReproducesTheDataset) {
  TempDir tmp;
  fs::create_directories(tmp / "images");
  fs::copy_file(kImages / "kitchen_0001.png", tmp / "images" / "kitchen_0001.png");
  fs::copy_file(kImages / "desk_0002.png", tmp / "images" / "desk_0002.png");
  fs::create_directories(tmp / "scenes");
  spit(tmp / "scenes" / "kitchen_0001.pcd", "not read by ingest");
  std::vector<Record> d;
  for (int i = 0; i < 4; ++i) {
    Record r;
    r.id = "rt-" + std::to_string(i);
    if (i % 2 == 0) r.cloud = CloudRef{"scenes/kitchen_0001.pcd", CloudFormat::kPcd, std::nullopt, std::nullopt};
    r.split = i % 2 ? Split::kVal : Split::kTrain;
    const std::string name = i % 2 ? "desk_0002.png" : "kitchen_0001.png";
    r.image = {"images/" + name, 640, 480, *sha256_file(tmp / "images" / name)};
    for (int k = 0; k < (i == 3 ? 3 : 4); ++k) {  // every region in some role
      const double x = 12.345678 + 101.3 * k + i, y = 33.3333333 + 47.7 * k;
      r.regions.push_back({{x, y, x + 60.123456789, y + 81.987654321}, k % 2 ? "cup" : "", std::nullopt});
    }
    r.candidates = {0, 1, 2};
    r.target = i % 3;
    r.utterance = "I want \"something\" #" + std::to_string(i);
    if (i != 3) {
      // Round 1 asks about a region outside R_0 on odd records; R_1 holds one region outside R_0.
      r.rounds.push_back({i % 2 ? 3 : 1, "Is it this?", "No, the other one", {r.target, 3}});
    }
    d.push_back(r);
  }
  ASSERT_TRUE(write_imdial_file(tmp / "d.imdial.jsonl", d).ok());
  TasksOptions t;
  t.input = tmp / "d.imdial.jsonl";
  t.output = tmp / "tasks.json";
  t.image_url = "https://cdn.example.org/imdial/";
  t.cloud_url = "/data/local-files/?d=imdial/scenes/";
  TasksReport tr = labelstudio_tasks(t);
  ASSERT_TRUE(tr.errors.empty()) << tr.errors[0].str();
  EXPECT_EQ(tr.tasks, 4u);
  EXPECT_TRUE(tr.warnings.empty());
  EXPECT_NE(slurp(t.output).find(R"("cloud":"/data/local-files/?d=imdial/scenes/kitchen_0001.pcd")"), std::string::npos);

  IngestOptions o = options_for(t.output, tmp / "images");
  o.clouds_dir = tmp / "scenes";
  o.output = tmp / "back.imdial.jsonl";
  o.use_predictions = true;
  IngestReport back = ingest_labelstudio(o);
  ASSERT_TRUE(back.errors.empty()) << back.errors[0].str();
  EXPECT_TRUE(back.skipped.empty());
  ASSERT_EQ(back.records, d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    Record got = back.dataset[i];
    const Record& want = d[i];
    ASSERT_EQ(got.regions.size(), want.regions.size()) << want.id;
    for (std::size_t k = 0; k < want.regions.size(); ++k) {
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(got.regions[k].box.corners()[c], want.regions[k].box.corners()[c], 1e-6);
      got.regions[k].box = want.regions[k].box;
    }
    got.source.clear();
    EXPECT_EQ(got, want) << want.id;
  }
  // A cloud reference that resolves to no file is a warning (the record is kept without a cloud),
  // and with require_clouds (--strict) an error naming the task's field.
  fs::remove(tmp / "scenes" / "kitchen_0001.pcd");
  IngestReport kept = ingest_labelstudio(o);
  ASSERT_TRUE(kept.errors.empty()) << kept.errors[0].str();
  EXPECT_EQ(kept.records, back.records);
  ASSERT_EQ(kept.warnings.count(std::string(kCloudNotFound)), 1u);
  EXPECT_GE(kept.warnings.at(std::string(kCloudNotFound)), 1u);
  IngestOptions strict = o;
  strict.require_clouds = true;
  IngestReport lost = ingest_labelstudio(strict);
  ASSERT_FALSE(lost.errors.empty());
  EXPECT_NE(lost.errors[0].str().find(": data.cloud: point cloud '/data/local-files/?d=imdial/scenes/kitchen_0001.pcd' "
                                      "not found under --clouds, --images or beside the image (tried "),
            std::string::npos)
      << lost.errors[0].str();
  EXPECT_NE(lost.errors[0].str().find("); give its folder with --clouds"), std::string::npos) << lost.errors[0].str();
  spit(tmp / "scenes" / "kitchen_0001.pcd", "not read by ingest");
  IngestOptions no_folder = o;
  no_folder.clouds_dir = tmp / "no-such-folder";
  IngestReport bad_dir = ingest_labelstudio(no_folder);
  ASSERT_EQ(bad_dir.errors.size(), 1u);
  EXPECT_EQ(bad_dir.errors[0].str(), "--clouds: '" + no_folder.clouds_dir.string() + "' is not a folder");
  // Without --use-predictions the tasks hold nothing to ingest, and say so.
  o.use_predictions = false;
  IngestReport none = ingest_labelstudio(o);
  EXPECT_EQ(none.records, 0u);
  EXPECT_EQ(none.skipped.size(), 4u);
}

// ------------------------------------------------------------------ the binary

using imdial::testing::run_imdial;

TEST(LabelStudioCli, IngestPrintsSummaryAndStrictExitsOne) {
  TempDir tmp;
  const std::string out = (tmp / "o.jsonl").string();
  auto r = run_imdial({"ingest", "labelstudio", (kData / "imdial-export.json").string(), "-o", out, "--images",
                       kImages.string(), "--report", (tmp / "r.json").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote 6 records"), std::string::npos);
  EXPECT_NE(r.err.find("imdial: labelstudio: 8 tasks, 6 records, 4 skipped"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(tmp / "r.json"));
  auto strict = run_imdial({"ingest", "labelstudio", (kData / "imdial-export.json").string(), "-o", out, "--images",
                            kImages.string(), "--strict"});
  EXPECT_EQ(strict.exit_code, 1);
}

TEST(LabelStudioCli, MalformedExportExitsTwoWithOneLine) {
  TempDir tmp;
  imdial::testing::spit(tmp / "bad.json", R"([{"id": 1, "data": {"image": "a.png"} "annotations": []}])");
  auto r = run_imdial({"ingest", "labelstudio", (tmp / "bad.json").string(), "-o", (tmp / "o.jsonl").string(),
                       "--images", kImages.string()});
  EXPECT_EQ(r.exit_code, 2);
  auto lines = imdial::testing::lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;  // nothing was read: the error alone, no summary
  EXPECT_NE(lines[0].find("bad.json:@38: task 0: malformed JSON"), std::string::npos) << lines[0];
  EXPECT_FALSE(fs::exists(tmp / "o.jsonl"));
  auto bad_choice = run_imdial({"ingest", "labelstudio", (tmp / "bad.json").string(), "-o", "x", "--images",
                                kImages.string(), "--annotations", "newest"});
  EXPECT_EQ(bad_choice.exit_code, 2);
  EXPECT_NE(bad_choice.err.find("--annotations: unknown choice 'newest'"), std::string::npos) << bad_choice.err;
}

TEST(LabelStudioCli, ConfigBoxesTasksAndConvert) {
  TempDir tmp;
  auto config = run_imdial({"labelstudio", "config"});
  EXPECT_EQ(config.exit_code, 0);
  EXPECT_EQ(config.out, *read_input(kSource / "data/labelstudio/imdial.xml", "a file"));
  auto boxes = run_imdial({"labelstudio", "boxes", (kData / "rotated-rectangles.json").string()});
  EXPECT_EQ(boxes.exit_code, 0) << boxes.err;
  EXPECT_EQ(imdial::testing::lines_of(boxes.out).size(), 25u);
  EXPECT_NE(boxes.err.find("3 tasks, 25 rectangles"), std::string::npos);
  // Without --images, convert says what ingest says (the images are where sizes come from).
  auto no_images = run_imdial({"convert", "--from", "labelstudio", (kData / "one-task.json").string(), "-o", (tmp / "c.jsonl").string()});
  EXPECT_EQ(no_images.exit_code, 2);
  EXPECT_EQ(no_images.err, "imdial: --images: give --images DIR (the folder of the export's images); for images kept in Label "
                           "Studio's storage, imdial ingest labelstudio EXPORT --no-images\n");
  auto convert = run_imdial({"convert", "--from", "labelstudio", (kData / "one-task.json").string(), "--images", kImages.string(),
                             "-o", (tmp / "c.jsonl").string()});
  EXPECT_EQ(convert.exit_code, 0) << convert.err;
  EXPECT_TRUE(read_imdial_file(tmp / "c.jsonl").ok());
  auto tasks = run_imdial({"labelstudio", "tasks", (tmp / "c.jsonl").string(), "-o", (tmp / "t.json").string(),
                           "--image-url", "/data/local-files/?d=imdial/"});
  EXPECT_EQ(tasks.exit_code, 0) << tasks.err;
  EXPECT_NE(read_input(tmp / "t.json", "a file")->find(R"("image":"/data/local-files/?d=imdial/kitchen_0001.png")"), std::string::npos);
}

}  // namespace
}  // namespace imdial::converters
