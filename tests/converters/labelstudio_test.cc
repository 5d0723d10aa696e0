// Label Studio ingest: mapping and config, hand-written exports (every case of issue 3), several
// annotations and predictions, --categories and --no-images. The malformed cases, streaming and
// threads are in labelstudio_reading_test.cc; the boxes layer and tasks back out in their own.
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

// ------------------------------------------------------------------ mapping and config

TEST(LabelStudioMapping, ShippedFileEqualsTheBuiltInDefault) {
  auto m = read_labelstudio_mapping(kSource / "data/labelstudio/imdial.mapping.json");
  ASSERT_TRUE(m.ok()) << m.error().str();
  const LabelStudioMapping& d = default_labelstudio_mapping();
  EXPECT_EQ(m->image_key, d.image_key);
  EXPECT_EQ(m->image_tag, d.image_tag);
  EXPECT_EQ(m->box_control, d.box_control);
  EXPECT_EQ(m->labels, d.labels);
  EXPECT_EQ(m->texts, d.texts);
  EXPECT_EQ(m->category_control, d.category_control);
  EXPECT_EQ(m->ignore, d.ignore);
  EXPECT_EQ(m->link_relations, d.link_relations);
  EXPECT_EQ(m->iou_threshold, d.iou_threshold);
  EXPECT_EQ(m->record_id_key, d.record_id_key);
  EXPECT_EQ(m->split_key, d.split_key);
  EXPECT_EQ(m->cloud_key, d.cloud_key);
  EXPECT_EQ(m->cloud_format, d.cloud_format);
  EXPECT_EQ(m->cloud_intrinsics, d.cloud_intrinsics);
  EXPECT_EQ(m->cloud_depth_scale, d.cloud_depth_scale);
}

TEST(LabelStudioMapping, ConfigNamesEveryControlAndLabelOfTheMapping) {
  auto xml = read_input(kSource / "data/labelstudio/imdial.xml", "a file");
  ASSERT_TRUE(xml.ok());
  const LabelStudioMapping& d = default_labelstudio_mapping();
  auto has = [&](const std::string& s) { return xml->find(s) != std::string::npos; };
  EXPECT_TRUE(has("<Image name=\"" + d.image_tag + "\" value=\"$" + d.image_key + "\""));
  EXPECT_TRUE(has("<RectangleLabels name=\"" + d.box_control + "\" toName=\"" + d.image_tag + "\" canRotate=\"false\""));
  EXPECT_TRUE(has("rotateControl=\"false\""));
  for (const auto& [label, roles] : d.labels) EXPECT_TRUE(has("<Label value=\"" + label + "\"")) << label;
  for (const auto& [control, role] : d.texts) EXPECT_TRUE(has("<TextArea name=\"" + control + "\"")) << control;
  EXPECT_TRUE(has("<TextArea name=\"" + d.category_control + "\" toName=\"scene\" perRegion=\"true\""));
  EXPECT_TRUE(has("<Relation value=\"" + d.link_relations[0] + "\""));
  for (const auto& c : d.ignore) EXPECT_TRUE(has("name=\"" + c + "\"")) << c;
  EXPECT_EQ(xml->find("required=\"true\""), std::string::npos);  // turns would block the first save
}

TEST(LabelStudioMapping, BadMappingsGiveOneLineErrors) {
  auto bad_role = parse_labelstudio_mapping(
      R"({"imdial_labelstudio_mapping":1,"boxes":{"labels":{"A":["chosen"]}},"texts":{"u":"utterance"}})", "m.json");
  ASSERT_FALSE(bad_role.ok());
  EXPECT_NE(bad_role.error().str().find("m.json: boxes.labels.A: unknown box role 'chosen'"), std::string::npos)
      << bad_role.error().str();
  auto no_target = parse_labelstudio_mapping(
      R"({"imdial_labelstudio_mapping":1,"boxes":{"labels":{"A":"candidate:0"}},"texts":{"u":"utterance"}})", "m.json");
  ASSERT_FALSE(no_target.ok());
  EXPECT_NE(no_target.error().str().find("no label has the role 'target'"), std::string::npos);
  auto depth = parse_labelstudio_mapping(
      R"({"imdial_labelstudio_mapping":1,"boxes":{"labels":{"A":"target"}},"texts":{"u":"utterance"},)"
      R"("cloud":{"data_key":"depth","format":"depth16-png"}})", "m.json");
  ASSERT_FALSE(depth.ok());
  EXPECT_EQ(depth.error().str(), "m.json: cloud: depth16-png needs intrinsics and depth_scale");
  auto camera = parse_labelstudio_mapping(
      R"({"imdial_labelstudio_mapping":1,"boxes":{"labels":{"A":"target"}},"texts":{"u":"utterance"},)"
      R"("cloud":{"data_key":"depth","format":"depth16-png","depth_scale":0.001,)"
      R"("intrinsics":{"fx":615,"fy":615,"cx":320,"cy":240}}})", "m.json");
  ASSERT_TRUE(camera.ok()) << camera.error().str();
  EXPECT_EQ(camera->cloud_key, "depth");
  EXPECT_EQ(camera->cloud_format, CloudFormat::kDepth16Png);
  EXPECT_EQ(camera->cloud_intrinsics, (Intrinsics{615, 615, 320, 240}));
  auto version = parse_labelstudio_mapping(R"({"imdial_labelstudio_mapping":2})", "m.json");
  ASSERT_FALSE(version.ok());
  EXPECT_NE(version.error().message.find("unsupported mapping version 2"), std::string::npos);
}

// ------------------------------------------------------------------ ingest of the realistic fixture

TEST(LabelStudioIngest, RealisticExportIngestsEveryCase) {
  TempDir tmp;
  IngestOptions o = options_for(kData / "imdial-export.json");
  o.output = tmp / "out.imdial.jsonl";
  o.report_file = tmp / "report.json";
  IngestReport r = ingest_labelstudio(o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  EXPECT_EQ(r.tasks, 8u);
  EXPECT_EQ(r.records, 6u);

  // Task 17: upload prefix, IoU matching of Q1/R1 to R0, per-region categories, ignored flag.
  const Record* t17 = find_record(r, "ls-17");
  ASSERT_NE(t17, nullptr);
  ASSERT_EQ(t17->regions.size(), 3u);
  expect_box(t17->regions[0].box, 100, 150, 200, 300);
  expect_box(t17->regions[1].box, 300, 120, 390, 290);
  expect_box(t17->regions[2].box, 430, 200, 560, 330);
  EXPECT_EQ(t17->regions[0].category, "cup");
  EXPECT_EQ(t17->regions[1].category, "water bottle");
  EXPECT_EQ(t17->regions[2].category, "can");  // trimmed
  EXPECT_EQ(t17->utterance, "I am thirsty");
  EXPECT_EQ(t17->candidates, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(t17->target, 0);
  ASSERT_EQ(t17->rounds.size(), 1u);
  EXPECT_EQ(t17->rounds[0].ask, 1);
  EXPECT_EQ(t17->rounds[0].question, "Do you want the water bottle?");
  EXPECT_EQ(t17->rounds[0].answer, "No, something with caffeine.");
  EXPECT_EQ(t17->rounds[0].candidates, (std::vector<int>{0, 2}));
  EXPECT_EQ(fs::path(t17->image.file).filename(), "kitchen_0001.png");
  EXPECT_EQ(t17->image.sha256, *sha256_file(kImages / "kitchen_0001.png"));
  EXPECT_EQ(t17->image.width, 640);
  EXPECT_EQ(t17->image.height, 480);
  ASSERT_GE(t17->source.size(), 4u);
  EXPECT_EQ(t17->source[1].second, SourceValue(std::int64_t{17}));
  EXPECT_EQ(t17->source[2].second, SourceValue(std::string("40")));
  EXPECT_EQ(t17->source[3].second, SourceValue(std::int64_t{5}));

  // Task 18: local-files ?d=, completed_by object, string annotation id, relations, negative width.
  const Record* t18 = find_record(r, "ls-18");
  ASSERT_NE(t18, nullptr);
  ASSERT_EQ(t18->regions.size(), 2u);
  expect_box(t18->regions[0].box, 50, 60, 150, 200);
  expect_box(t18->regions[1].box, 200, 220, 320, 400);
  EXPECT_EQ(t18->target, 1);
  EXPECT_EQ(t18->rounds.at(0).ask, 1);
  EXPECT_EQ(t18->rounds.at(0).candidates, (std::vector<int>{1}));
  EXPECT_EQ(t18->regions[1].category, "screwdriver");
  EXPECT_EQ(t18->source.back().second, SourceValue(std::string("answerer@lab.example")));
  EXPECT_EQ(fs::path(t18->image.file).filename(), "desk_0002.png");

  // Task 19: s3:// reference; cancelled annotation skipped; drafts and predictions ignored.
  const Record* t19 = find_record(r, "ls-19");
  ASSERT_NE(t19, nullptr);
  EXPECT_EQ(t19->rounds.at(0).ask, 1);
  EXPECT_EQ(t19->rounds.at(0).candidates, (std::vector<int>{0}));
  EXPECT_EQ(r.ignored_predictions, 1u);
  EXPECT_EQ(r.ignored_drafts, 1u);

  // Task 20: gs://, no original size (decoded size used), a rotated Q1 matched by IoU, two text entries.
  const Record* t20 = find_record(r, "ls-20");
  ASSERT_NE(t20, nullptr);
  ASSERT_EQ(t20->regions.size(), 1u);
  EXPECT_EQ(t20->rounds.at(0).ask, 0);
  EXPECT_EQ(t20->rounds.at(0).answer, "Yes, that one");
  EXPECT_EQ(r.warnings.at("original_width/height missing; decoded image size used"), 1u);
  EXPECT_EQ(r.warnings.at("rotated rectangle replaced by its enclosing axis-aligned box"), 1u);
  EXPECT_EQ(r.warnings.at("negative width/height normalised"), 1u);
  EXPECT_EQ(r.warnings.at("text area with several entries joined with spaces"), 1u);

  // Task 21: https URL with a query; no question yet (test-split style record, no rounds).
  const Record* t21 = find_record(r, "ls-21");
  ASSERT_NE(t21, nullptr);
  EXPECT_TRUE(t21->rounds.empty());
  EXPECT_EQ(t21->candidates, (std::vector<int>{0, 1}));

  // scene-24: string task id, pre-1.0 "completions", parentID links.
  const Record* t24 = find_record(r, "ls-scene-24");
  ASSERT_NE(t24, nullptr);
  EXPECT_EQ(t24->rounds.at(0).ask, 1);
  EXPECT_EQ(t24->rounds.at(0).candidates, (std::vector<int>{0}));
  EXPECT_EQ(t24->source[1].second, SourceValue(std::string("scene-24")));

  // Nothing dropped silently: every skip is listed with task id and reason.
  std::vector<std::string> listed;
  for (const auto& s : r.skipped) listed.push_back(s.task + "/" + s.annotation + ": " + s.reason);
  ASSERT_EQ(listed.size(), 4u) << ::testing::PrintToString(listed);
  EXPECT_EQ(listed[0], "19/51: cancelled annotation (was_cancelled)");
  EXPECT_EQ(listed[1], "22/62: empty annotation (no results)");
  EXPECT_EQ(listed[2], "22/: no usable annotation (0 cancelled, 1 empty)");
  EXPECT_NE(listed[3].find("23/63: incomplete: round 1 has no answer (answer1), R_1 boxes 'R1'"), std::string::npos)
      << listed[3];
  EXPECT_NE(r.summary().find("8 tasks, 6 records, 4 skipped"), std::string::npos) << r.summary();

  // The output is a valid IM-Dial file holding exactly these records.
  LoadedDataset back = read_imdial_file(o.output);
  ASSERT_TRUE(back.ok()) << back.errors[0].str();
  EXPECT_EQ(back.records, r.dataset);
  auto report = read_input(o.report_file, "a file");
  ASSERT_TRUE(report.ok());
  EXPECT_NE(report->find(R"({"task":"23","annotation":"63","reason":"incomplete: round 1)"), std::string::npos);
}

TEST(LabelStudioIngest, StreamedOutputEqualsTheKeptRecordsAndErrorsWriteNothing) {
  TempDir tmp;
  IngestOptions kept = options_for(kData / "imdial-export.json");
  kept.output = tmp / "kept.imdial.jsonl";
  IngestReport a = ingest_labelstudio(kept);
  ASSERT_TRUE(a.errors.empty()) << a.errors[0].str();
  IngestOptions streamed = kept;
  streamed.output = tmp / "streamed.imdial.jsonl";
  streamed.keep_records = false;
  IngestReport b = ingest_labelstudio(streamed);
  ASSERT_TRUE(b.errors.empty()) << b.errors[0].str();
  EXPECT_EQ(b.records, a.records);
  EXPECT_TRUE(b.dataset.empty());
  std::stringstream want;
  write_imdial(want, a.dataset);
  EXPECT_EQ(slurp(streamed.output), want.str());
  EXPECT_EQ(slurp(streamed.output), slurp(kept.output));
  // A task that fails after records were streamed: no output, no temporary left beside it.
  std::string text = slurp(kData / "imdial-export.json");
  const auto last = text.rfind(']');
  ASSERT_NE(last, std::string::npos);
  text.replace(last, 1, R"(,{"id":999,"data":{"image":"missing.png"},"annotations":[{"id":1,"result":[)"
               R"({"id":"r","from_name":"utterance","to_name":"scene","type":"textarea","value":{"text":["I am thirsty"]}}]}]}])");
  spit(tmp / "broken.json", text);
  IngestOptions broken = streamed;
  broken.input = tmp / "broken.json";
  broken.output = tmp / "broken.imdial.jsonl";
  IngestReport c = ingest_labelstudio(broken);
  ASSERT_FALSE(c.errors.empty());
  EXPECT_NE(c.errors[0].str().find("task 999"), std::string::npos) << c.errors[0].str();
  EXPECT_FALSE(fs::exists(broken.output));
  for (const auto& e : fs::directory_iterator(tmp.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(LabelStudioIngest, JsonMinAndDictRootAndNoImagesFolder) {
  IngestOptions o = options_for(kData / "imdial-export.min.json");
  auto text = read_input(o.input, "a file");
  ASSERT_TRUE(text.ok());
  IngestReport r = ingest_labelstudio_text(*text, "min.json", o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  EXPECT_TRUE(r.json_min);
  ASSERT_EQ(r.records, 1u);
  const Record& rec = r.dataset[0];
  EXPECT_EQ(rec.id, "ls-17");
  expect_box(rec.regions[0].box, 100, 150, 200, 300);
  EXPECT_EQ(rec.regions[0].category, "cup");  // matched by geometry
  EXPECT_EQ(rec.rounds.at(0).ask, 1);
  EXPECT_EQ(rec.rounds.at(0).question, "Do you want the water bottle?");
  EXPECT_EQ(rec.source.back().second, SourceValue(std::int64_t{5}));
  EXPECT_EQ(r.skipped.size(), 1u);  // the record with only task data (no annotation)

  auto one = read_input(kData / "one-task.json", "a file");
  ASSERT_TRUE(one.ok());
  IngestOptions no_images;
  no_images.input = "one-task.json";
  IngestReport d = ingest_labelstudio_text(*one, "one-task.json", no_images);
  ASSERT_TRUE(d.errors.empty()) << d.errors[0].str();
  ASSERT_EQ(d.records, 1u);
  EXPECT_EQ(d.dataset[0].image.file, "kitchen_0001.png");  // the upload prefix stripped
  EXPECT_TRUE(d.dataset[0].image.sha256.empty());
  EXPECT_EQ(d.dataset[0].split, Split::kVal);  // data.imdial_split
  EXPECT_EQ(d.dataset[0].id, "kitchen-val-1");  // data.imdial_id
}

// ------------------------------------------------------------------ several annotations, predictions

const char* kTwoAnnotations = R"([{"id": 30, "data": {"image": "kitchen_0001.png"}, "annotations": [
 {"id": 1, "completed_by": 1, "ground_truth": false, "updated_at": "2023-01-01T10:00:00.000000Z", "result": [
  {"id":"t","type":"rectanglelabels","from_name":"box","to_name":"scene","original_width":640,"original_height":480,
   "value":{"x":10,"y":10,"width":10,"height":10,"rotation":0,"rectanglelabels":["R0_target"]}},
  {"id":"u","type":"textarea","from_name":"utterance","to_name":"scene","value":{"text":["first"]}}]},
 {"id": 2, "completed_by": 2, "ground_truth": true, "updated_at": "UPDATED", "result": [
  {"id":"t","type":"rectanglelabels","from_name":"box","to_name":"scene","original_width":640,"original_height":480,
   "value":{"x":20,"y":20,"width":10,"height":10,"rotation":0,"rectanglelabels":["R0_target"]}},
  {"id":"u","type":"textarea","from_name":"utterance","to_name":"scene","value":{"text":["second"]}}]}]}])";

std::string two_annotations(const std::string& updated) {
  std::string s = kTwoAnnotations;
  s.replace(s.find("UPDATED"), 7, updated);
  return s;
}

IngestReport ingest_with(const std::string& text, AnnotationChoice choice) {
  IngestOptions o = options_for("mem.json");
  o.annotations = choice;
  return ingest_labelstudio_text(text, "mem.json", o);
}

TEST(LabelStudioIngest, SeveralAnnotationsNeedAnExplicitChoice) {
  const std::string text = two_annotations("2023-01-02T10:00:00.000000Z");
  IngestReport single = ingest_with(text, AnnotationChoice::kSingle);
  ASSERT_EQ(single.errors.size(), 1u);
  EXPECT_EQ(single.errors[0].str(),
            "mem.json:@1: task 30: annotations: 2 usable annotations (1, 2); choose with --annotations latest, "
            "ground-truth or each");
  IngestReport latest = ingest_with(text, AnnotationChoice::kLatest);
  ASSERT_TRUE(latest.errors.empty());
  ASSERT_EQ(latest.records, 1u);
  EXPECT_EQ(latest.dataset[0].utterance, "second");
  IngestReport older = ingest_with(two_annotations("2022-12-31T10:00:00.000000Z"), AnnotationChoice::kLatest);
  ASSERT_EQ(older.records, 1u);
  EXPECT_EQ(older.dataset[0].utterance, "first");
  IngestReport gt = ingest_with(two_annotations("2022-12-31T10:00:00.000000Z"), AnnotationChoice::kGroundTruth);
  ASSERT_EQ(gt.records, 1u);
  EXPECT_EQ(gt.dataset[0].utterance, "second");
  IngestReport each = ingest_with(text, AnnotationChoice::kEach);
  ASSERT_EQ(each.records, 2u);
  EXPECT_EQ(each.dataset[0].id, "ls-30-a1");
  EXPECT_EQ(each.dataset[1].id, "ls-30-a2");
  IngestReport tie = ingest_with(two_annotations("2023-01-01T10:00:00.000000Z"), AnnotationChoice::kLatest);
  ASSERT_EQ(tie.errors.size(), 1u);
  EXPECT_NE(tie.errors[0].message.find("annotations 1, 2 are equally latest"), std::string::npos);
}

TEST(LabelStudioIngest, PredictionsOnlyWithTheFlag) {
  std::string text = R"([{"id": 31, "data": {"image": "kitchen_0001.png"}, "annotations": [], "predictions": [
   {"id": 4, "model_version": "m", "result": [
    {"id":"t","type":"rectanglelabels","from_name":"box","to_name":"scene","original_width":640,"original_height":480,
     "value":{"x":10,"y":10,"width":10,"height":10,"rotation":0,"rectanglelabels":["R0_target"]}},
    {"id":"u","type":"textarea","from_name":"utterance","to_name":"scene","value":{"text":["predicted"]}}]}]}])";
  IngestOptions o = options_for("mem.json");
  IngestReport off = ingest_labelstudio_text(text, "mem.json", o);
  EXPECT_EQ(off.records, 0u);
  ASSERT_EQ(off.skipped.size(), 1u);
  EXPECT_EQ(off.skipped[0].reason, "no usable annotation (only predictions; see --use-predictions)");
  o.use_predictions = true;
  IngestReport on = ingest_labelstudio_text(text, "mem.json", o);
  ASSERT_EQ(on.records, 1u);
  EXPECT_EQ(on.dataset[0].utterance, "predicted");
  EXPECT_EQ(on.dataset[0].source[2].first, "prediction");
}


// --categories: free-text categories as annotators type them mapped to the list's names; the
// unknown ones kept and reported, one warning kind each.
TEST(LabelStudioIngest, CategoriesMapToTheListAndUnknownOnesAreReported) {
  auto category = [](const std::string& region, const std::string& text) {
    return R"({"id":")" + region + R"(","type":"textarea","from_name":"category","to_name":"scene","value":{"text":[")" + text + R"("]}})";
  };
  const std::string text = task_with(rect("t", "R0_target", kGeom) + "," + rect("o", "R0", R"("x":50,"y":50,"width":20,"height":20)") +
                                     "," + rect("z", "R0", R"("x":70,"y":10,"width":20,"height":20)") + "," + kUtt + "," +
                                     category("t", "Coke cans ") + "," + category("o", "box of cereal") + "," + category("z", "teapot"));
  IngestOptions o = options_for("mem.json");
  auto list = CategoryList::parse("coke can: can of coke\ncereal box: box of cereal\n", "cats.txt");
  ASSERT_TRUE(list.ok()) << list.error().str();
  o.categories = std::make_shared<const CategoryList>(std::move(*list));
  IngestReport r = ingest_labelstudio_text(text, "mem.json", o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  ASSERT_EQ(r.dataset.size(), 1u);
  std::vector<std::string> got;
  for (const Region& g : r.dataset[0].regions) got.push_back(g.category);
  EXPECT_EQ(got, (std::vector<std::string>{"coke can", "cereal box", "teapot"}));
  ASSERT_EQ(r.warnings.count("category 'teapot' is not in cats.txt: kept as written"), 1u);
  // Without a list the categories stay as typed.
  IngestReport plain = ingest_labelstudio_text(text, "mem.json", options_for("mem.json"));
  ASSERT_EQ(plain.dataset.size(), 1u);
  EXPECT_EQ(plain.dataset[0].regions[0].category, "Coke cans");  // (ingest trims the typed text)
}


// --no-images: sizes from the export, the reference kept as image.file, no hash; a task without
// sizes is an error naming it; the commands that need pixels say the image is not local.
TEST(LabelStudioIngest, NoImagesKeepsTheReferenceAndTakesTheSizeFromTheExport) {
  TempDir tmp;
  const std::string text = R"([{"id": 40, "data": {"image": "/data/upload/3/1f2e3d4c-kitchen_0001.png"}, "annotations": [{"id": 9, "result": [)" +
                           rect("t", "R0_target", kGeom) + "," + kUtt + "]}]}]";
  imdial::testing::spit(tmp / "e.json", text);
  IngestOptions o;
  o.input = tmp / "e.json";
  o.output = tmp / "d.imdial.jsonl";
  o.no_images = true;
  IngestReport r = ingest_labelstudio(o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  LoadedDataset d = read_imdial_file(o.output);
  ASSERT_EQ(d.records.size(), 1u);
  EXPECT_EQ(d.records[0].image.file, "/data/upload/3/1f2e3d4c-kitchen_0001.png");
  EXPECT_EQ(d.records[0].image.size(), (Size{640, 480}));
  EXPECT_TRUE(d.records[0].image.sha256.empty());
  // Export needs the pixels: one line saying why and how; --image-root finds the upload by its name.
  auto no_root = imdial::testing::run_imdial({"export", "all", o.output.string(), "-o", (tmp / "x").string()});
  EXPECT_EQ(no_root.exit_code, 2);
  EXPECT_EQ(no_root.err, "imdial: " + o.output.string() + ":1: image.file: record 'ls-40': image "
                         "'/data/upload/3/1f2e3d4c-kitchen_0001.png' is a Label Studio reference, not a local file "
                         "(ingested with --no-images): give --image-root DIR, the folder holding them\n");
  auto rooted = imdial::testing::run_imdial({"export", "all", o.output.string(), "-o", (tmp / "x").string(), "--image-root", kImages.string()});
  EXPECT_EQ(rooted.exit_code, 0) << rooted.err;
  // Without sizes there is nothing to take them from.
  const std::string no_size = R"([{"id": 41, "data": {"image": "s3://bucket/a.png"}, "annotations": [{"id": 9, "result": [)" +
                              rect("t", "R0_target", kGeom, R"("image_rotation":0)") + "," + kUtt + "]}]}]";
  IngestReport bad = ingest_labelstudio_text(no_size, "e.json", o);
  ASSERT_EQ(bad.errors.size(), 1u);
  EXPECT_EQ(bad.errors[0].str(), "e.json:@1: task 41: annotation 9: result[0].original_width: missing: with --no-images the "
                                 "image's size comes from original_width/original_height");
}

}  // namespace
}  // namespace imdial::converters
