// How the Label Studio ingest reads: one-line errors for each malformed case, byte offsets,
// unknown controls, EXIF orientation, streaming across chunks, thread counts, rounding.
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

// ------------------------------------------------------------------ malformed cases: one line each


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

}  // namespace
}  // namespace imdial::converters
