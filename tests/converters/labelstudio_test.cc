// Label Studio: mapping and config, ingest of hand-written exports (every case of issue 3),
// one-line errors for each malformed case, the generic boxes layer on real third-party exports,
// and the ingest(tasks(D)) round trip.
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
#include "support/test_support.h"

namespace imdial::converters {
namespace {

using imdial::testing::TempDir;
namespace fs = std::filesystem;

using imdial::testing::slurp;
using imdial::testing::spit;
const fs::path kSource = IMDIAL_SOURCE_DIR;
const fs::path kData = fs::path(IMDIAL_TEST_DATA) / "labelstudio";
const fs::path kImages = kSource / "data" / "examples" / "images";

const Record* find_record(const IngestReport& r, const std::string& id) {
  for (const Record& rec : r.dataset)
    if (rec.id == id) return &rec;
  return nullptr;
}

IngestOptions options_for(const fs::path& input, const fs::path& images = kImages) {
  IngestOptions o;
  o.input = input;
  o.images_dir = images;
  return o;
}

void expect_box(const Box& b, double x1, double y1, double x2, double y2) {
  EXPECT_NEAR(b.x1, x1, 1e-9);
  EXPECT_NEAR(b.y1, y1, 1e-9);
  EXPECT_NEAR(b.x2, x2, 1e-9);
  EXPECT_NEAR(b.y2, y2, 1e-9);
}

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

// ------------------------------------------------------------------ malformed cases: one line each

// A single-task export around `results` (JSON list items), image kitchen_0001.png.
std::string task_with(const std::string& results, const std::string& extra = "") {
  return R"([{"id": 40, "data": {"image": "kitchen_0001.png")" + extra + R"(}, "annotations": [{"id": 9, "result": [)" +
         results + "]}]}]";
}
std::string rect(const std::string& id, const std::string& label, const std::string& geometry,
                 const std::string& extra = R"("original_width":640,"original_height":480,"image_rotation":0)") {
  return R"({"id":")" + id + R"(","type":"rectanglelabels","from_name":"box","to_name":"scene",)" + extra +
         R"(,"value":{)" + geometry + R"(,"rotation":0,"rectanglelabels":[")" + label + R"("]}})";
}
const std::string kGeom = R"("x":10,"y":10,"width":20,"height":20)";
const std::string kUtt = R"({"id":"u","type":"textarea","from_name":"utterance","to_name":"scene","value":{"text":["hi"]}})";

struct BadCase {
  std::string name;
  std::string text;
  std::string expected;  // substring of the one-line error
};

std::vector<BadCase> bad_cases() {
  const std::string target = rect("t", "R0_target", kGeom);
  return {
      {"MissingComma", R"([{"id": 1, "data": {"image": "a.png"} "annotations": []}])",
       "mem.json:@38: task 0: malformed JSON"},
      {"Unclosed", R"([{"id": 1, "data": {"image": "a.png"}, "annotations": []})",
       "unexpected end of file (the task array is not closed with ']')"},
      {"GarbageBetweenTasks", R"([{"id": 1, "annotations": [], "data": {}} x])", "mem.json:@42: expected ',' or ']' after task 0, got 'x'"},
      {"ScalarRoot", "42", "mem.json:@0: expected '[' (a task array) or '{' (one task), got '4'"},
      {"Empty", "  ", "empty file"},
      {"PercentTimes100", task_with(rect("t", "R0_target", R"("x":1000,"y":10,"width":20,"height":20)") + "," + kUtt),
       "task 40: annotation 9: result[0].value.x: outside [0, 100] percent"},
      {"WidthPastTheEdge", task_with(rect("t", "R0_target", R"("x":90,"y":10,"width":20,"height":20)") + "," + kUtt),
       "result[0].value.width: outside [0, 100] percent"},
      {"ImageRotation",
       task_with(rect("t", "R0_target", kGeom, R"("original_width":640,"original_height":480,"image_rotation":90)") + "," + kUtt),
       "result[0].image_rotation: 90 degrees"},
      {"UnknownLabel", task_with(rect("t", "R2", kGeom) + "," + kUtt),
       "result[0].value.rectanglelabels: unknown label 'R2' (not in the mapping); see --mapping or --ignore-unknown"},
      {"UnknownControl",
       task_with(target + "," + R"({"id":"n","type":"textarea","from_name":"notes","to_name":"scene","value":{"text":["x"]}})"),
       "result[1].from_name: unknown control 'notes' (type textarea) not in the mapping"},
      {"PolygonOnTheBoxControl",
       task_with(R"({"id":"p","type":"polygonlabels","from_name":"box","to_name":"scene","value":{"points":[]}})"),
       "result[0].type: 'polygonlabels' for the box control 'box'"},
      {"WrongImageTag",
       task_with(R"({"id":"t","type":"rectanglelabels","from_name":"box","to_name":"img","value":{"x":1,"y":1,"width":1,"height":1}})"),
       "result[0].to_name: 'img' is not the image tag 'scene'"},
      {"MissingX", task_with(rect("t", "R0_target", R"("y":10,"width":20,"height":20)")), "result[0].value.x: missing"},
      {"StringCoordinate", task_with(rect("t", "R0_target", R"("x":"10","y":10,"width":20,"height":20)")),
       "result[0].value.x: expected a number, got a string"},
      {"ImageNotFound", R"([{"id": 41, "data": {"image": "/data/upload/3/0a1b2c3d-missing.png"}, "annotations": [{"id": 1, "result": [)" +
                            target + "," + kUtt + "]}]}]",
       "task 41: annotation 1: data.image: image '/data/upload/3/0a1b2c3d-missing.png' not found under --images"},
      {"SizeMismatch", task_with(rect("t", "R0_target", kGeom, R"("original_width":800,"original_height":600)") + "," + kUtt),
       "the export says 800x600 but"},
      {"TwoTargets", task_with(target + "," + rect("t2", "R0_target", kGeom) + "," + kUtt),
       "task 40: annotation 9: 2 target boxes (label 'R0_target')"},
      {"IouTie", task_with(target + "," + rect("t2", "R0", kGeom) + "," + rect("q", "Q1", kGeom) + "," + kUtt),
       "result[2]: box 'q' matches the R_0 boxes 't' and 't2' equally (IoU 1.000000); link it with a relation"},
      {"RelationToNothing",
       task_with(target + "," + R"({"type":"relation","from_id":"t","to_id":"ghost","direction":"right"})" + "," + kUtt),
       "result[1]: links region 'ghost', which has no box"},
      {"BadSplit", task_with(target + "," + kUtt, R"(, "imdial_split": "holdout")"), "data.imdial_split: unknown split 'holdout'"},
      {"NoTaskId", R"([{"data": {"image": "a.png"}, "annotations": []}])", "task 0.id: missing"},
      {"CategoryWithoutBox",
       task_with(target + "," + kUtt + "," +
                 R"({"id":"zz","type":"textarea","from_name":"category","to_name":"scene","value":{"text":["cup"]}})"),
       "result[2].id: category for region 'zz', which has no box"},
      {"DuplicateIds", "[" + task_with(target + "," + kUtt).substr(1, task_with(target + "," + kUtt).size() - 2) + "," +
                           task_with(target + "," + kUtt).substr(1),
       "duplicate record id 'ls-40'"},
  };
}

class LabelStudioBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(LabelStudioBadInput, OneLineErrorAndNothingWritten) {
  const BadCase& c = GetParam();
  TempDir tmp;
  const fs::path in = tmp / "mem.json";
  imdial::testing::spit(in, c.text);
  IngestOptions o = options_for(in);
  o.output = tmp / "out.jsonl";
  IngestReport r = ingest_labelstudio_text(c.text, "mem.json", o);
  ASSERT_EQ(r.errors.size(), 1u) << c.name;
  const std::string line = r.errors[0].str();
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_NE(line.find(c.expected), std::string::npos) << line;
  EXPECT_EQ(line.rfind("mem.json:@", 0), 0u) << line;  // file and byte offset first
  // The file path gives the same error (streamed), and no output.
  IngestReport f = ingest_labelstudio(o);
  ASSERT_FALSE(f.errors.empty());
  EXPECT_EQ(f.errors[0].message, r.errors[0].message);
  EXPECT_EQ(f.errors[0].offset, r.errors[0].offset);
  EXPECT_FALSE(fs::exists(o.output));
}

INSTANTIATE_TEST_SUITE_P(Cases, LabelStudioBadInput, ::testing::ValuesIn(bad_cases()),
                         [](const auto& info) { return info.param.name; });

TEST(LabelStudioIngest, ByteOffsetPointsIntoTheRightTask) {
  // The second task is broken; its offset in the file, not in the task, is reported.
  const std::string good = R"({"id": 1, "data": {"image": "a.png"}, "annotations": []})";
  const std::string text = "[\n" + good + ",\n" + R"({"id": 2, "data": {"image": "a.png"}, "annotations": [tru]})" + "\n]";
  IngestOptions o = options_for("mem.json");
  IngestReport r = ingest_labelstudio_text(text, "mem.json", o);
  ASSERT_EQ(r.errors.size(), 1u);
  const std::size_t second = text.find("{\"id\": 2");
  EXPECT_GE(r.errors[0].offset, static_cast<std::int64_t>(second));
  EXPECT_LE(r.errors[0].offset, static_cast<std::int64_t>(text.find("tru]") + 3));
  EXPECT_EQ(r.errors[0].field, "task 1");
}

TEST(LabelStudioIngest, IgnoreUnknownSkipsAndLists) {
  IngestOptions o = options_for("mem.json");
  o.ignore_unknown = true;
  const std::string text = task_with(rect("t", "R0_target", kGeom) + "," + rect("x", "R2", kGeom) + "," + kUtt + "," +
                                     R"({"id":"n","type":"textarea","from_name":"notes","to_name":"scene","value":{"text":["x"]}})");
  IngestReport r = ingest_labelstudio_text(text, "mem.json", o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0].str();
  ASSERT_EQ(r.records, 1u);
  EXPECT_EQ(r.dataset[0].regions.size(), 1u);
  ASSERT_EQ(r.skipped.size(), 3u);
  EXPECT_EQ(r.skipped[0].reason, "unknown control 'notes' (textarea)");
  EXPECT_EQ(r.skipped[1].region, "x");
  EXPECT_EQ(r.skipped[1].reason, "unknown label 'R2' ignored");
  EXPECT_EQ(r.skipped[2].reason, "box with no known label skipped");
}

TEST(LabelStudioIngest, ExifOrientationIsCheckedAgainstTheExport) {
  TempDir tmp;
  // A 640x480 JPEG whose EXIF orientation (6: turn 90 degrees clockwise) makes it 480x640 on screen.
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<unsigned char> jpg;
  ASSERT_TRUE(cv::imencode(".jpg", img, jpg));
  const unsigned char exif[] = {0xFF, 0xE1, 0x00, 0x22, 'E', 'x', 'i', 'f', 0, 0, 'I', 'I', 0x2A, 0, 8, 0, 0, 0, 1, 0,
                                0x12, 0x01, 3, 0, 1, 0, 0, 0, 6, 0, 0, 0, 0, 0, 0, 0};
  jpg.insert(jpg.begin() + 2, std::begin(exif), std::end(exif));
  imdial::testing::spit(tmp / "turned.jpg", std::string(jpg.begin(), jpg.end()));
  IngestOptions o = options_for("mem.json", tmp.path());
  auto with_size = [&](const std::string& size) {
    std::string t = task_with(rect("t", "R0_target", kGeom, size) + "," + kUtt);
    t.replace(t.find("kitchen_0001.png"), 16, "turned.jpg");
    return ingest_labelstudio_text(t, "mem.json", o);
  };
  IngestReport landscape = with_size(R"("original_width":640,"original_height":480)");
  ASSERT_EQ(landscape.errors.size(), 1u);
  EXPECT_NE(landscape.errors[0].message.find("decodes to 480x640 (width and height swapped: EXIF orientation"),
            std::string::npos)
      << landscape.errors[0].str();
  IngestReport portrait = with_size(R"("original_width":480,"original_height":640)");
  ASSERT_TRUE(portrait.errors.empty()) << portrait.errors[0].str();
  EXPECT_EQ(portrait.dataset[0].image.width, 480);
  expect_box(portrait.dataset[0].regions[0].box, 48, 64, 144, 192);
}

TEST(LabelStudioIngest, StreamsAcrossChunksWithTrickyStrings) {
  // More than one 4 MiB chunk, and strings holding brackets, quotes and backslashes.
  TempDir tmp;
  std::string text = "[";
  const std::string note(3000, 'n');
  for (int i = 0; i < 1500; ++i) {
    if (i) text += ",\n";
    text += R"({"id": )" + std::to_string(i) + R"(, "data": {"image": "kitchen_0001.png", "note": "a \"}] { [ \\ )" + note +
            R"("}, "annotations": [{"id": 1, "result": [)" + rect("t", "R0_target", kGeom) + "," +
            R"({"id":"u","type":"textarea","from_name":"utterance","to_name":"scene","value":{"text":["say \"]}\" \\"]}})" +
            "]}]}";
  }
  text += "]";
  ASSERT_GT(text.size(), std::size_t{4} << 20);  // more than one chunk
  imdial::testing::spit(tmp / "big.json", text);
  IngestOptions o = options_for(tmp / "big.json");
  o.output = tmp / "big.jsonl";
  IngestReport f = ingest_labelstudio(o);
  ASSERT_TRUE(f.errors.empty()) << f.errors[0].str();
  EXPECT_EQ(f.records, 1500u);
  EXPECT_EQ(f.bytes, text.size());
  EXPECT_EQ(f.dataset.back().utterance, "say \"]}\" \\");
  IngestReport m = ingest_labelstudio_text(text, "big.json", o);
  EXPECT_EQ(m.dataset, f.dataset);
}

// Tasks go to worker threads in 4 MiB batches and are committed in file order: the output, the
// report (skips, warnings, counts) and the errors must not depend on the thread count.
TEST(LabelStudioIngest, ThreadCountChangesNothing) {
  TempDir tmp;
  const std::string note(3000, 'n');
  auto export_with = [&](bool errors) {
    std::string text = "[";
    for (int i = 0; i < 4000; ++i) {
      if (i) text += ",\n";
      const int id = errors && i % 997 == 500 ? i - 1 : i;  // a task id twice: duplicate record
      std::string results = rect("t", "R0_target", i % 13 == 0 ? R"("x":30,"y":10,"width":-20,"height":20)" : kGeom) + "," + kUtt;
      std::string ann = R"({"id": 1, "result": [)" + results + "]}";
      if (i % 211 == 0) ann = R"({"id": 2, "was_cancelled": true, "result": [)" + results + "]}";
      if (errors && i % 1499 == 700) results = rect("t", "no_such_label", kGeom);
      if (errors && i % 1499 == 700) ann = R"({"id": 1, "result": [)" + results + "]}";
      text += R"({"id": )" + std::to_string(id) + R"(, "data": {"image": "kitchen_0001.png", "note": ")" + note +
              R"("}, "annotations": [)" + ann + "]}";
    }
    return text + "]";
  };
  for (bool errors : {false, true}) {
    const std::string text = export_with(errors);
    ASSERT_GT(text.size(), std::size_t{8} << 20);  // three batches or more
    spit(tmp / "big.json", text);
    std::string want_report, want_output;
    std::vector<std::string> want_errors;
    for (unsigned threads : {1u, 2u, 5u}) {
      IngestOptions o = options_for(tmp / "big.json");
      o.output = tmp / ((errors ? "bad" : "out") + std::to_string(threads) + ".jsonl");
      o.threads = threads;
      o.max_errors = 5;
      IngestReport r = ingest_labelstudio(o);
      std::vector<std::string> errs;
      for (const Error& e : r.errors) errs.push_back(e.str());
      if (errors) {
        EXPECT_EQ(errs.size(), 5u);  // 4 duplicates + 2 unknown labels, cut at max_errors
        EXPECT_FALSE(fs::exists(o.output));
      } else {
        EXPECT_TRUE(errs.empty()) << errs[0];
        EXPECT_EQ(r.records, 4000u - 19u);  // every 211th annotation is cancelled
        EXPECT_EQ(r.skipped.size(), 38u);  // each: the annotation, then its task (no usable one)
        EXPECT_EQ(r.warnings["negative width/height normalised"], 4000u / 13 + 1 - 2);  // 2 of them cancelled
      }
      if (threads == 1) {
        want_report = r.to_json();
        want_errors = errs;
        if (!errors) want_output = slurp(o.output);
        continue;
      }
      EXPECT_EQ(r.to_json(), want_report) << threads << " threads";
      EXPECT_EQ(errs, want_errors) << threads << " threads";
      if (!errors) {
        EXPECT_EQ(slurp(o.output), want_output) << threads << " threads";
      }
    }
    if (errors) {
      ASSERT_FALSE(want_errors.empty());
      EXPECT_NE(want_errors[0].find("duplicate record id 'ls-499'"), std::string::npos) << want_errors[0];
    }
  }
}

// Images decode on their own thread and a record is checked against its image's decoded size
// when it is committed: the errors still come in file order, next to the other tasks' errors,
// whatever the thread count, and the max_errors cut still keeps the first ones.
TEST(LabelStudioIngest, ImageChecksAtCommitKeepFileOrder) {
  TempDir tmp;
  fs::create_directories(tmp / "images");
  fs::copy_file(kImages / "kitchen_0001.png", tmp / "images" / "kitchen_0001.png");
  spit(tmp / "images" / "broken.png", "\x89PNG not really");
  const std::string note(3000, 'n');
  std::string text = "[";
  for (int i = 0; i < 3000; ++i) {
    if (i) text += ",\n";
    std::string image = "kitchen_0001.png";
    std::string results = rect("t", "R0_target", kGeom) + "," + kUtt;
    if (i == 100) results = rect("t", "R0_target", kGeom, R"("original_width":641,"original_height":480)") + "," + kUtt;
    if (i == 1700) image = "broken.png";  // the export gives the size: checked at commit
    if (i == 2100) {                      // no size in the export: the decode is waited for
      image = "broken.png";
      results = rect("t", "R0_target", kGeom, R"("image_rotation":0)") + "," + kUtt;
    }
    if (i == 2500) results = rect("t", "no_such_label", kGeom);
    text += R"({"id": )" + std::to_string(i) + R"(, "data": {"image": ")" + image + R"(", "note": ")" + note +
            R"("}, "annotations": [{"id": 1, "result": [)" + results + "]}]}";
  }
  text += "]";
  ASSERT_GT(text.size(), std::size_t{8} << 20);  // three batches or more
  spit(tmp / "big.json", text);
  for (std::size_t max_errors : {100u, 2u}) {
    for (unsigned threads : {1u, 2u, 5u}) {
      IngestOptions o = options_for(tmp / "big.json", tmp / "images");
      o.output = tmp / "out.jsonl";
      o.threads = threads;
      o.max_errors = max_errors;
      IngestReport r = ingest_labelstudio(o);
      EXPECT_FALSE(fs::exists(o.output));
      ASSERT_EQ(r.errors.size(), max_errors == 2 ? 2u : 4u) << threads << " threads";
      EXPECT_NE(r.errors[0].str().find("task 100: annotation 1: original_width/original_height: the export says 641x480 but"),
                std::string::npos) << r.errors[0].str();
      EXPECT_NE(r.errors[1].str().find("broken.png"), std::string::npos) << r.errors[1].str();
      EXPECT_NE(r.errors[1].str().find("cannot decode image"), std::string::npos) << r.errors[1].str();
      if (max_errors == 2) continue;
      EXPECT_NE(r.errors[2].str().find("cannot decode image"), std::string::npos) << r.errors[2].str();
      EXPECT_NE(r.errors[3].str().find("unknown label 'no_such_label'"), std::string::npos) << r.errors[3].str();
      EXPECT_EQ(r.records, 3000u - 4u);
    }
  }
}

// A task that cannot be parsed stops the ingest; a structural error after it is not reached,
// whatever the thread count (the reading may have got there first on other threads).
TEST(LabelStudioIngest, NothingIsReportedAfterTheStopWhateverTheThreads) {
  const std::string text = R"([{"id": 1, "data": {"image": "a.png"}, "annotations": [tru]}, x])";
  for (unsigned threads : {1u, 2u, 5u}) {
    IngestOptions o = options_for("mem.json");
    o.threads = threads;
    IngestReport r = ingest_labelstudio_text(text, "mem.json", o);
    ASSERT_EQ(r.errors.size(), 1u) << threads << " threads: " << r.errors.back().str();
    EXPECT_EQ(r.errors[0].field, "task 0");
  }
}

TEST(LabelStudioIngest, RoundingIsOptIn) {
  const std::string text = task_with(rect("t", "R0_target", R"("x":27.08333333333334,"y":10.1,"width":10,"height":10)") + "," + kUtt);
  IngestOptions o = options_for("mem.json");
  IngestReport exact = ingest_labelstudio_text(text, "mem.json", o);
  ASSERT_EQ(exact.records, 1u);
  EXPECT_NE(exact.dataset[0].regions[0].box.x1, 173.0);  // 173.33333333333337: kept
  EXPECT_NEAR(exact.dataset[0].regions[0].box.x1, 173.3333333333, 1e-6);
  o.round_pixels = true;
  IngestReport rounded = ingest_labelstudio_text(text, "mem.json", o);
  ASSERT_EQ(rounded.records, 1u);
  EXPECT_EQ(rounded.dataset[0].regions[0].box.x1, 173.0);
  EXPECT_EQ(rounded.dataset[0].regions[0].box.y1, 48.0);
}

TEST(LabelStudioIngest, DatasetFormatRowReadsWithDefaults) {
  const DatasetFormat* f = find_dataset_format("labelstudio");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->write, nullptr);
  std::ifstream in(kData / "imdial-export.json", std::ios::binary);
  FormatContext ctx;
  ctx.images_dir = kImages;
  ConvertStats stats;
  LoadedDataset d = f->read(in, "imdial-export.json", ctx, stats);
  EXPECT_EQ(d.records.size(), 6u);
  // The table's reader has no report: each skip comes back as a located line.
  ASSERT_EQ(d.errors.size(), 4u);
  EXPECT_EQ(d.errors[0].str(), "imdial-export.json: task 19: annotation 51: skipped: cancelled annotation (was_cancelled) "
                               "(use imdial ingest labelstudio for a report)");
}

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
  ASSERT_TRUE(without.errors.empty()) << without.errors[0].str();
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
  auto convert = run_imdial({"convert", "--from", "labelstudio", (kData / "one-task.json").string(), "-o",
                             (tmp / "c.jsonl").string()});
  EXPECT_EQ(convert.exit_code, 0) << convert.err;
  EXPECT_TRUE(read_imdial_file(tmp / "c.jsonl").ok());
  auto tasks = run_imdial({"labelstudio", "tasks", (tmp / "c.jsonl").string(), "-o", (tmp / "t.json").string(),
                           "--image-url", "/data/local-files/?d=imdial/"});
  EXPECT_EQ(tasks.exit_code, 0) << tasks.err;
  EXPECT_NE(read_input(tmp / "t.json", "a file")->find(R"("image":"/data/local-files/?d=imdial/kitchen_0001.png")"), std::string::npos);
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

TEST(CategoryList, NamesSynonymsPluralsAndItsErrors) {
  auto list = CategoryList::parse("# comment\ncoke can: can of coke, Coca-Cola can\nmug\nglass: tumbler  # drinking glass\n", "c.txt");
  ASSERT_TRUE(list.ok()) << list.error().str();
  EXPECT_EQ(list->names(), (std::vector<std::string>{"coke can", "mug", "glass"}));
  EXPECT_EQ(list->canonical("Coke_Cans"), "coke can");
  EXPECT_EQ(list->canonical("cans of coke"), std::nullopt);  // only the last word's plural
  EXPECT_EQ(list->canonical("coca cola can"), "coke can");
  EXPECT_EQ(list->canonical("MUGS"), "mug");
  EXPECT_EQ(list->canonical("glasses"), "glass");
  EXPECT_EQ(list->canonical("tumblers"), "glass");
  EXPECT_EQ(list->canonical("cup"), std::nullopt);
  EXPECT_EQ(CategoryList::parse("mug\ncup: Mug\n", "c.txt").error().str(), "c.txt:2: 'Mug' already stands for 'mug'");
  EXPECT_EQ(CategoryList::parse("mug: , cup\n", "c.txt").error().str(), "c.txt:1: an empty synonym of 'mug'");
  EXPECT_EQ(CategoryList::parse(": cup\n", "c.txt").error().str(), "c.txt:1: a line without a category name");
  EXPECT_EQ(CategoryList::parse("# nothing\n", "c.txt").error().str(), "c.txt: no categories");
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
