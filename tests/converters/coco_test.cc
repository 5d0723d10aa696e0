// COCO and YOLO (converters/COCO.md): what each writes, what comes back, the paths, and every
// error of --from coco. The stream round trip of the table is in dataset_formats_test.cc.
#include "imdial/converters/coco.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "imdial/formats/imdial_io.h"
#include "imdial/formats/json_read.h"
#include "support/test_support.h"

namespace imdial::converters {
namespace {

namespace fs = std::filesystem;

// Two dialogues on one image (sharing a region), one on another; one region without a category,
// a cloud, a hash, fractional corners.
std::vector<Record> records() {
  std::vector<Record> out(3);
  for (int i = 0; i < 3; ++i) {
    Record& r = out[i];
    r.id = "r" + std::to_string(i);
    r.split = i == 2 ? Split::kVal : Split::kTrain;
    r.image = {i == 2 ? "img/b.png" : "img/a.png", 640, 480, i == 2 ? "" : std::string(64, 'a')};
    r.regions = {{{5.03, 20.2, 15.15, 220.7}, "coke can", std::nullopt}, {{300, 40, 400, 90}, i == 1 ? "" : "mug", std::nullopt}};
    r.candidates = {0, 1};
    r.utterance = "I am thirsty " + std::to_string(i);
    r.rounds = {{1, "Do you want the mug?", "No.", {0}}};
    r.target = 0;
    if (i == 0) r.cloud = CloudRef{"clouds/a.pcd", CloudFormat::kPcd, std::nullopt, std::nullopt};
    r.source = {{"pass", std::int64_t{i}}};
  }
  return out;
}

struct Files {
  testing::TempDir dir;
  fs::path data;
  Files() {
    fs::create_directories(dir / "a" / "img");
    testing::spit(dir / "a" / "img" / "a.png", "png a");
    testing::spit(dir / "a" / "img" / "b.png", "png b");
    data = dir / "a" / "d.imdial.jsonl";
    EXPECT_TRUE(write_imdial_file(data, records()).ok());
    fs::create_directories(dir / "b");
    fs::create_directories(dir / "c");
  }
};

ConvertReport run(const fs::path& in, const fs::path& out, std::string from, std::string to, fs::path dataset = {}) {
  ConvertOptions o;
  o.input = in;
  o.output = out;
  o.from = std::move(from);
  o.to = std::move(to);
  o.context.dataset = std::move(dataset);
  return convert(o);
}

TEST(Coco, WritesImagesAnnotationsCategoriesAndTheDialogues) {
  Files f;
  ASSERT_TRUE(run(f.data, f.dir / "b" / "c.json", "imdial", "coco").errors.empty());
  JsonDocument doc;
  const std::string text = testing::slurp(f.dir / "b" / "c.json");
  ASSERT_TRUE(doc.parse(text, "c.json").ok());
  simdjson::dom::element root = doc.root();
  ASSERT_EQ(root["images"].get_array().size(), 2u);
  // Image a: 3 distinct regions over its two dialogues (the coke can is shared); image b: 2.
  EXPECT_EQ(root["annotations"].get_array().size(), 5u);
  EXPECT_EQ(std::string(root["images"].at(0)["file_name"].get_string().value()), "../a/img/a.png");
  EXPECT_EQ(root["images"].at(0)["imdial"]["dialogues"].get_array().size(), 2u);
  // The uncategorised region's category: id 0, marked; the others by name, in name order.
  auto cats = root["categories"].get_array();
  ASSERT_EQ(cats.size(), 3u);
  EXPECT_EQ(std::string(cats.at(0)["name"].get_string().value()), "unlabelled");
  EXPECT_EQ(cats.at(0)["id"].get_int64().value(), 0);
  EXPECT_EQ(std::string(cats.at(1)["name"].get_string().value()), "coke can");
  auto bbox = root["annotations"].at(0)["bbox"].get_array();
  EXPECT_DOUBLE_EQ(bbox.at(2).get_double().value(), 15.15 - 5.03);
}

TEST(Coco, ReadsBackTheSameRecordsInTheirOrderWithPathsForTheNewPlace) {
  Files f;
  ASSERT_TRUE(run(f.data, f.dir / "b" / "c.json", "imdial", "coco").errors.empty());
  // Back beside the original: byte for byte.
  ASSERT_TRUE(run(f.dir / "b" / "c.json", f.dir / "a" / "back.imdial.jsonl", "coco", "imdial").errors.empty());
  EXPECT_EQ(testing::slurp(f.dir / "a" / "back.imdial.jsonl"), testing::slurp(f.data));
  // Elsewhere: the same records with their paths rebased.
  ASSERT_TRUE(run(f.dir / "b" / "c.json", f.dir / "c" / "e.imdial.jsonl", "coco", "imdial").errors.empty());
  LoadedDataset back = read_imdial_file(f.dir / "c" / "e.imdial.jsonl");
  ASSERT_EQ(back.records.size(), 3u);
  EXPECT_EQ(back.records[0].image.file, "../a/img/a.png");
  EXPECT_EQ(back.records[0].cloud->file, "../a/clouds/a.pcd");
  EXPECT_EQ(back.records[1].regions[1].category, "");
  EXPECT_EQ(back.records[2].id, "r2");
}

TEST(Coco, ABoxEditedInAnotherToolComesBackEdited) {
  Files f;
  ASSERT_TRUE(run(f.data, f.dir / "b" / "c.json", "imdial", "coco").errors.empty());
  std::string text = testing::slurp(f.dir / "b" / "c.json");
  const std::string before = "\"bbox\":[300,40,100,50]";
  ASSERT_NE(text.find(before), std::string::npos);
  text.replace(text.find(before), before.size(), "\"bbox\":[305,40,100,50]");
  testing::spit(f.dir / "b" / "c.json", text);
  // An annotation no dialogue names (added in another tool) is said, not dropped silently.
  ASSERT_EQ(text.substr(text.size() - 3), "]}\n");
  text.insert(text.size() - 3, R"(,{"id":99,"image_id":1,"category_id":1,"bbox":[1,1,5,5]})");
  testing::spit(f.dir / "b" / "c.json", text);
  ConvertReport edited = run(f.dir / "b" / "c.json", f.dir / "a" / "back.imdial.jsonl", "coco", "imdial");
  ASSERT_TRUE(edited.errors.empty()) << edited.errors[0].str();
  ASSERT_EQ(edited.stats.warnings.size(), 1u);
  EXPECT_EQ(edited.stats.warnings[0], "1 COCO annotations are no dialogue's region: not in the output (--from coco --dataset D "
                                      "adds such boxes to D's records)");
  LoadedDataset back = read_imdial_file(f.dir / "a" / "back.imdial.jsonl");
  EXPECT_EQ(back.records[0].regions[1].box, (Box{305, 40, 405, 90}));
  EXPECT_EQ(back.records[0].regions[0].box, (Box{5.03, 20.2, 15.15, 220.7}));  // the exact corners where unedited
}

TEST(Coco, DatasetGetsADetectorsBoxesAsRegionsOfTheRecordsOfTheirImage) {
  Files f;
  // A detector's file: images by file name only, no imdial members.
  testing::spit(f.dir / "b" / "det.json", R"({"images":[{"id":7,"file_name":"a.png","width":640,"height":480},
    {"id":8,"file_name":"unknown.png","width":640,"height":480}],
    "categories":[{"id":1,"name":"bottle"}],
    "annotations":[{"id":1,"image_id":7,"category_id":1,"bbox":[1,2,3,4],"score":0.9},
                   {"id":2,"image_id":8,"category_id":1,"bbox":[5,5,5,5],"score":0.8}]})");
  ConvertReport r = run(f.dir / "b" / "det.json", f.dir / "c" / "p.imdial.jsonl", "coco", "imdial", f.data);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  ASSERT_EQ(r.stats.warnings.size(), 2u);
  EXPECT_EQ(r.stats.warnings[0], "1 COCO images match no record of " + f.data.string());
  EXPECT_EQ(r.stats.warnings[1], "2 boxes added to the records' regions (COCO scores are not kept)");
  LoadedDataset out = read_imdial_file(f.dir / "c" / "p.imdial.jsonl");
  ASSERT_EQ(out.records.size(), 3u);
  for (int i : {0, 1}) {
    ASSERT_EQ(out.records[i].regions.size(), 3u);
    EXPECT_EQ(out.records[i].regions[2].box, (Box{1, 2, 4, 6}));
    EXPECT_EQ(out.records[i].regions[2].category, "bottle");
  }
  EXPECT_EQ(out.records[2].regions.size(), 2u);
  EXPECT_EQ(out.records[0].image.file, "../a/img/a.png");
}

TEST(Coco, EveryBadInputIsOneLocatedError) {
  Files f;
  auto error_of = [&](const std::string& json, const fs::path& dataset = {}) {
    testing::spit(f.dir / "b" / "bad.json", json);
    ConvertReport r = run(f.dir / "b" / "bad.json", f.dir / "c" / "o.jsonl", "coco", "imdial", dataset);
    EXPECT_FALSE(fs::exists(f.dir / "c" / "o.jsonl"));
    return r.errors.empty() ? std::string("no error") : r.errors[0].str();
  };
  const std::string bad = (f.dir / "b" / "bad.json").string();
  EXPECT_EQ(error_of(R"([{"image_id":1,"bbox":[1,2,3,4]}])", f.data),
            bad + ": a COCO results list (a JSON array) names images only by id: give the COCO file with its \"images\" and "
                  "\"annotations\"");
  EXPECT_EQ(error_of(R"({"images":[],"annotations":[],"categories":[]})"),
            bad + ": a COCO file without imdial's dialogues (images[].imdial): give --dataset D to add its boxes to D's "
                  "records as regions");
  const std::string one_image = R"({"images":[{"id":1,"file_name":"a.png","width":640,"height":480}],"categories":[{"id":1,"name":"x"}],)";
  EXPECT_EQ(error_of(one_image + R"("annotations":[{"id":1,"image_id":2,"category_id":1,"bbox":[1,2,3,4]}]})", f.data),
            bad + ": annotations[0].image_id: no image has id 2");
  EXPECT_EQ(error_of(one_image + R"("annotations":[{"id":1,"image_id":1,"category_id":5,"bbox":[1,2,3,4]}]})", f.data),
            bad + ": annotations[0].category_id: no category has id 5");
  EXPECT_EQ(error_of(one_image + R"("annotations":[{"id":1,"image_id":1,"category_id":1,"bbox":[1,2,3]}]})", f.data),
            bad + ": annotations[0].bbox: a COCO bbox is [x, y, width, height]");
  EXPECT_EQ(error_of(R"({"images":[{"id":1,"file_name":"a.png","width":640,"height":480,"imdial":{"dialogues":[
      {"id":"x","split":"val","utterance":"u","candidates":[0],"rounds":[],"target":0,"annotations":[9]}]}}],
      "categories":[],"annotations":[]})"),
            bad + ": images[0].imdial.dialogues[0].annotations[0]: names no annotation of this image");
  EXPECT_EQ(error_of(R"({"images":[{"id":1,"file_name":"a.png","width":640,"height":480,"imdial":{"dialogues":[
      {"id":"x","split":"val","utterance":"u","candidates":[3],"rounds":[],"target":0,"annotations":[]}]}}],
      "categories":[],"annotations":[]})"),
            bad + ": images[0].imdial.dialogues[0].candidates[0]: region index 3 out of range (0 regions)");
  EXPECT_EQ(error_of(R"({"images":[],"annotations":[],"categories":[{"id":1,"name":"a"},{"id":1,"name":"b"}]})"),
            bad + ": categories[1]: category id 1 is used twice");
  // --dataset: a resized image's boxes, and a box outside the image.
  EXPECT_EQ(error_of(R"({"images":[{"id":1,"file_name":"a.png","width":1280,"height":960}],"categories":[],"annotations":[]})", f.data),
            bad + ": images[0].width: 1280x960 is not the size of record 'r0''s image (640x480): boxes of a resized image would land elsewhere");
  EXPECT_EQ(error_of(one_image + R"("annotations":[{"id":1,"image_id":1,"category_id":1,"bbox":[600,2,50,4]}]})", f.data),
            bad + ": annotations[0].bbox: box 600,2,650,6: reaches outside the 640x480 image (x2 650 > 640)");
  const std::string dialogue = R"({"id":"x","split":"val","utterance":"u","candidates":[0],"rounds":[],"target":0,"annotations":[1]})";
  EXPECT_EQ(error_of(R"({"images":[{"id":1,"file_name":"a.png","width":640,"height":480,"imdial":{"dialogues":[)" + dialogue + "," +
                     dialogue + R"(]}}],"categories":[{"id":1,"name":"x"}],"annotations":[{"id":1,"image_id":1,"category_id":1,"bbox":[1,2,3,4]}]})"),
            bad + ": images[0].imdial.dialogues[1].id: dialogue id 'x' is also images[0].imdial.dialogues[0]");
  // Two images of the dataset share the name the COCO file gives.
  std::vector<Record> two = records();
  two[2].image.file = "other/a.png";
  ASSERT_TRUE(write_imdial_file(f.dir / "a" / "two.imdial.jsonl", two).ok());
  EXPECT_EQ(error_of(one_image + R"("annotations":[]})", f.dir / "a" / "two.imdial.jsonl"),
            bad + ": images[0].file_name: file name 'a.png' matches 2 images of " + (f.dir / "a" / "two.imdial.jsonl").string() +
                ": give the path as the dataset resolves it");
  ConvertOptions o;
  o.input = f.data;
  o.output = f.dir / "c" / "o.jsonl";
  o.context.dataset = f.data;
  EXPECT_EQ(o.check().error().str(), "--dataset: only --from coco adds to a dataset's records");
}

// YOLO labels: "class cx cy w h" normalised, read back here to the boxes they stand for.
TEST(Yolo, WritesTheUltralyticsLayoutWhoseLabelsGiveTheBoxesBack) {
  Files f;
  const fs::path out = f.dir / "b" / "yolo";
  ConvertReport r = run(f.data, out, "imdial", "yolo");
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  EXPECT_EQ(testing::slurp(out / "classes.txt"), "coke can\nmug\nunlabelled\n");
  EXPECT_EQ(testing::slurp(out / "data.yaml"),
            "# IM-Dial as YOLO (imdial convert --to yolo; converters/COCO.md)\npath: .\ntrain: images/train\nval: images/val\n"
            "names:\n  0: \"coke can\"\n  1: \"mug\"\n  2: \"unlabelled\"\n");
  // The image links reach the images.
  EXPECT_EQ(testing::slurp(out / "images" / "train" / "a.png"), "png a");
  EXPECT_EQ(fs::read_symlink(out / "images" / "val" / "b.png").string(), "../../../../a/img/b.png");
  std::istringstream labels(testing::slurp(out / "labels" / "train" / "a.txt"));
  std::vector<std::pair<int, Box>> got;
  int cls;
  double cx, cy, w, h;
  while (labels >> cls >> cx >> cy >> w >> h)
    got.push_back({cls, {(cx - w / 2) * 640, (cy - h / 2) * 480, (cx + w / 2) * 640, (cy + h / 2) * 480}});
  const std::vector<std::pair<int, Box>> want = {{0, {5.03, 20.2, 15.15, 220.7}}, {1, {300, 40, 400, 90}}, {2, {300, 40, 400, 90}}};
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].first, want[i].first);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[i].second.corners()[k], want[i].second.corners()[k], 1e-6 * 640) << i;
  }
}

TEST(Yolo, AFolderThatIsNotEmptyIsRefusedAndLeftAsItWas) {
  Files f;
  const fs::path out = f.dir / "b" / "yolo";
  fs::create_directories(out);
  testing::spit(out / "mine.txt", "keep");
  ConvertReport r = run(f.data, out, "imdial", "yolo");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].str(), out.string() + ": exists and is not empty: yolo writes a new folder (remove it or choose another -o)");
  EXPECT_EQ(testing::snapshot(f.dir / "b"), (std::vector<std::pair<std::string, std::string>>{{"yolo", "<dir>"}, {"yolo/mine.txt", "keep"}}));
  // An empty folder is taken.
  fs::remove(out / "mine.txt");
  EXPECT_TRUE(run(f.data, out, "imdial", "yolo").errors.empty());
  // A failure part way leaves no folder and no staging folder: an image whose name is as long as a
  // name can be, so that its label file's name ("STEM.txt") is one byte too long.
  const std::string long_name = std::string(253, 'x') + ".a";
  imdial::testing::spit(f.dir / "a" / "img" / long_name, "png x");
  std::vector<Record> long_records = records();
  long_records[2].image.file = "img/" + long_name;
  ASSERT_TRUE(write_imdial_file(f.dir / "a" / "long.imdial.jsonl", long_records).ok());
  ConvertReport failed = run(f.dir / "a" / "long.imdial.jsonl", f.dir / "c" / "yolo", "imdial", "yolo");
  ASSERT_EQ(failed.errors.size(), 1u);
  EXPECT_NE(failed.errors[0].str().find(std::string(253, 'x') + ".txt"), std::string::npos) << failed.errors[0].str();
  // Named where it would have been in -o's folder, not in the staging folder.
  EXPECT_EQ(failed.errors[0].file, (f.dir / "c" / "yolo" / "labels" / "val" / (std::string(253, 'x') + ".txt")).string());
  EXPECT_TRUE(fs::is_empty(f.dir / "c"));
  // An image that is not there is refused before anything is made.
  std::vector<Record> missing_image = records();
  missing_image[2].image.file = "img/none.png";
  ASSERT_TRUE(write_imdial_file(f.dir / "a" / "missing.imdial.jsonl", missing_image).ok());
  ConvertReport no_image = run(f.dir / "a" / "missing.imdial.jsonl", f.dir / "c" / "yolo", "imdial", "yolo");
  ASSERT_EQ(no_image.errors.size(), 1u);
  EXPECT_NE(no_image.errors[0].str().find("record 'r2': image 'img/none.png' not found"), std::string::npos) << no_image.errors[0].str();
  EXPECT_TRUE(fs::is_empty(f.dir / "c"));
  // a.png and a.jpg in one split: two label files (labels are named by stem).
  imdial::testing::spit(f.dir / "a" / "img" / "a.jpg", "jpg a");
  std::vector<Record> stems = records();
  stems[1].image.file = "img/a.jpg";
  ASSERT_TRUE(write_imdial_file(f.dir / "a" / "stems.imdial.jsonl", stems).ok());
  ASSERT_TRUE(run(f.dir / "a" / "stems.imdial.jsonl", f.dir / "c" / "stems", "imdial", "yolo").errors.empty());
  EXPECT_TRUE(fs::exists(f.dir / "c" / "stems" / "labels" / "train" / "a.txt"));
  EXPECT_TRUE(fs::exists(f.dir / "c" / "stems" / "labels" / "train" / "a-2.txt"));
  EXPECT_EQ(imdial::testing::slurp(f.dir / "c" / "stems" / "images" / "train" / "a-2.jpg"), "jpg a");
  // "DIR/" is the folder DIR.
  EXPECT_TRUE(run(f.data, (f.dir / "c" / "slash").string() + "/", "imdial", "yolo").errors.empty());
  EXPECT_TRUE(fs::exists(f.dir / "c" / "slash" / "data.yaml"));
  ConvertReport missing = run(f.data, f.dir / "nowhere" / "yolo", "imdial", "yolo");
  ASSERT_EQ(missing.errors.size(), 1u);
  EXPECT_FALSE(fs::exists(f.dir / "nowhere"));
  ConvertOptions o;
  o.input = f.data;
  o.output = "x";
  o.from = "yolo";
  EXPECT_EQ(o.check().error().str(), "--from: format 'yolo' is write-only (readable: " + dataset_format_names(FormatUse::kRead) + ")");
  EXPECT_EQ(dataset_format_names(FormatUse::kRead).find("yolo"), std::string::npos);
}

}  // namespace
}  // namespace imdial::converters
