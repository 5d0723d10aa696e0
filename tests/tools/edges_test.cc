// The commands at their edges (issue 19), on the bundled sample: each test runs the real binary
// and checks the exact message, the exit code, and that a failed command left its outputs as they
// were. The one-line cases (a folder or an empty file where a file is expected, a JSON document
// where JSON Lines belong) are in tests/data/bad/ (bad_inputs_test.cc).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>

#include "support/test_support.h"

namespace imdial {
namespace {

namespace fs = std::filesystem;
using ::imdial::testing::lines_of;
using ::imdial::testing::run_imdial;
using ::imdial::testing::slurp;
using ::imdial::testing::snapshot;
using ::imdial::testing::spit;
using ::imdial::testing::TempDir;

const fs::path kSample = fs::path(IMDIAL_SOURCE_DIR) / "data" / "sample";
const std::string kExport = (kSample / "labelstudio-export.json").string();

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// A copy of the sample's images alone: the export's clouds are then nowhere to be found.
fs::path images_without_clouds(const TempDir& dir) {
  const fs::path images = dir / "elsewhere" / "images";
  fs::create_directories(images);
  for (const auto& e : fs::directory_iterator(kSample / "images"))
    if (e.path().extension() == ".png") fs::copy_file(e.path(), images / e.path().filename());
  return images;
}

TEST(IngestSample, TheReadmeFormFindsTheCloudsBesideTheImages) {
  TempDir dir;
  const fs::path out = dir / "d.imdial.jsonl";
  auto r = run_imdial({"ingest", "labelstudio", kExport, "-o", out.string(), "--images", (kSample / "images").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "imdial: labelstudio: 50 tasks, 50 records, 0 skipped, 0 warnings\n");
  const std::string text = slurp(out);
  EXPECT_EQ(count_of(text, "\n"), 50u);
  // "imdial-sample/images/learn0.png" and "imdial-sample/scenes/learn0.pcd" in the export: the
  // cloud is ../scenes/ from wherever the image was found.
  EXPECT_EQ(count_of(text, "\"cloud\":{\"file\":\""), 50u);
  EXPECT_NE(text.find("scenes/learn0.pcd\""), std::string::npos);
}

TEST(IngestSample, ACloudNotFoundIsOneWarningWithItsCountAndTheRecordIsKept) {
  TempDir dir;
  const fs::path images = images_without_clouds(dir);
  const fs::path out = dir / "d.imdial.jsonl";
  auto r = run_imdial({"ingest", "labelstudio", kExport, "-o", out.string(), "--images", images.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 2u) << r.err;
  EXPECT_EQ(lines[0].rfind("imdial: warning: point cloud not found: record kept without one (give its folder with "
                           "--clouds; --strict makes this an error) (50 times; first: task 40: annotation 100: point "
                           "cloud '/data/local-files/?d=imdial-sample/scenes/learn0.pcd' not found under --images or "
                           "beside the image (tried ",
                           0),
            0u)
      << lines[0];
  EXPECT_EQ(lines[1], "imdial: labelstudio: 50 tasks, 50 records, 0 skipped, 50 warnings");
  const std::string text = slurp(out);
  EXPECT_EQ(count_of(text, "\n"), 50u);
  EXPECT_EQ(count_of(text, "\"cloud\""), 0u);
}

TEST(IngestSample, StrictMakesItAnErrorSummarisedOnceAndSaysWhereItStopped) {
  TempDir dir;
  const fs::path images = images_without_clouds(dir);
  const fs::path out = dir / "d.imdial.jsonl";
  spit(out, "the old dataset\n");
  auto r = run_imdial({"ingest", "labelstudio", kExport, "-o", out.string(), "--images", images.string(), "--strict"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 5u) << r.err;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NE(lines[i].find(": task " + std::to_string(40 + i) + ": annotation " + std::to_string(100 + i) +
                            ": data.cloud: point cloud '"),
              std::string::npos)
        << lines[i];
    EXPECT_NE(lines[i].find("); give its folder with --clouds"), std::string::npos) << lines[i];
  }
  EXPECT_EQ(lines[3],
            "imdial: ... and 17 more like the last (data.cloud: point cloud '…' not found under --images or beside the "
            "image; give its folder with --clouds)");
  EXPECT_EQ(lines[4], "imdial: labelstudio: 20 tasks, 0 records, 0 skipped, 0 warnings; stopped after 20 errors; 30 "
                      "tasks not read");
  EXPECT_EQ(slurp(out), "the old dataset\n");
  // --max-errors moves the cut; --clouds resolves them.
  auto few = run_imdial({"ingest", "labelstudio", kExport, "-o", out.string(), "--images", images.string(), "--strict",
                         "--max-errors", "2"});
  EXPECT_EQ(lines_of(few.err).back(), "imdial: labelstudio: 2 tasks, 0 records, 0 skipped, 0 warnings; stopped after 2 "
                                      "errors; 48 tasks not read");
  auto ok = run_imdial({"ingest", "labelstudio", kExport, "-o", out.string(), "--images", images.string(), "--strict",
                        "--clouds", (kSample / "scenes").string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(count_of(slurp(out), "\"cloud\""), 50u);
}

TEST(IngestSample, AReportThatCannotBeWrittenFailsBeforeTheDatasetIsWritten) {
  TempDir dir;
  fs::create_directories(dir / "report-folder");
  const fs::path out = dir / "d.imdial.jsonl";
  const auto before = snapshot(dir.path());
  auto r = run_imdial({"ingest", "labelstudio", kExport, "-o", out.string(), "--images", (kSample / "images").string(),
                       "--report", (dir / "report-folder").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "imdial: " + (dir / "report-folder").string() + ": is a folder, not a file (the --report JSON)\n");
  EXPECT_EQ(snapshot(dir.path()), before);
  auto missing = run_imdial({"ingest", "labelstudio", kExport, "-o", out.string(), "--images",
                             (kSample / "images").string(), "--report", (dir / "no" / "r.json").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, "imdial: " + (dir / "no" / "r.json").string() + ": --report: cannot write: folder " +
                             (dir / "no").string() + " does not exist\n");
  EXPECT_EQ(snapshot(dir.path()), before);
}

TEST(ExportEdges, AFailedExportLeavesNoFolderAndAnOldOneAsItWas) {
  TempDir dir;
  spit(dir / "truncated.imdial.jsonl", "{\"imdial\":1,\"id\":\"r1\",\"split\":\"val\",\"ima\n");
  const auto before = snapshot(dir.path());
  auto r = run_imdial({"export", "all", (dir / "truncated.imdial.jsonl").string(), "-o", (dir / "ex" / "deeper").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "imdial: " + (dir / "truncated.imdial.jsonl").string() + ":1: unterminated JSON string\n");
  EXPECT_EQ(snapshot(dir.path()), before) << "the failed export left a folder behind";
  fs::create_directories(dir / "old");
  spit(dir / "old" / "val_vg.tsv", "old rows\n");
  const auto with_old = snapshot(dir.path());
  r = run_imdial({"export", "all", (dir / "truncated.imdial.jsonl").string(), "-o", (dir / "old").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(snapshot(dir.path()), with_old);
}

TEST(RunEdges, AnOutputThatCannotBeWrittenFailsBeforeAnyOtherIsWritten) {
  TempDir dir;
  auto ingest = run_imdial({"ingest", "labelstudio", kExport, "-o", (dir / "d.imdial.jsonl").string(), "--images",
                            (kSample / "images").string()});
  ASSERT_EQ(ingest.exit_code, 0) << ingest.err;
  auto train = run_imdial({"train-baseline", (dir / "d.imdial.jsonl").string(), "-o", (dir / "m.json").string()});
  ASSERT_EQ(train.exit_code, 0) << train.err;
  fs::create_directories(dir / "a-folder");
  const auto before = snapshot(dir.path());
  auto r = run_imdial({"run", (dir / "d.imdial.jsonl").string(), "--modules", "baseline:" + (dir / "m.json").string(),
                       "--user", "oracle", "-o", (dir / "traces.jsonl").string(), "--record",
                       (dir / "a-folder").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "imdial: " + (dir / "a-folder").string() + ": is a folder, not a file name for the output\n");
  EXPECT_EQ(snapshot(dir.path()), before) << "the traces were written although the run failed";
}

TEST(RunEdges, RunsThatDifferCanBeEvaluatedTogether) {
  TempDir dir;
  const std::string data = (dir / "d.imdial.jsonl").string(), model = (dir / "m.json").string();
  ASSERT_EQ(run_imdial({"ingest", "labelstudio", kExport, "-o", data, "--images", (kSample / "images").string()}).exit_code, 0);
  ASSERT_EQ(run_imdial({"train-baseline", data, "-o", model}).exit_code, 0);
  auto run = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"run", data, "--modules", "baseline:" + model, "--user", "oracle", "-o", (dir / out).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = run_imdial(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return (dir / out).string();
  };
  const std::string top = run("top.jsonl", {"--strategy", "top"}), info = run("info.jsonl", {"--strategy", "infogain"});
  const std::string plain = run("plain.jsonl", {}), lam = run("lambda.jsonl", {"--lambda", "0.5"});
  EXPECT_NE(slurp(top).find("\"method\":\"prograsp-top\""), std::string::npos);
  EXPECT_NE(slurp(info).find("\"method\":\"prograsp-infogain\""), std::string::npos);
  EXPECT_NE(slurp(plain).find("\"method\":\"prograsp\""), std::string::npos);  // the default strategy: the paper's name
  auto together = run_imdial({"eval", top, info, plain, "--dataset", data});
  EXPECT_EQ(together.exit_code, 0) << together.err;
  // Same name, different --lambda: one line for the whole file, with the count and the fix.
  auto clash = run_imdial({"eval", plain, lam, "--dataset", data});
  EXPECT_EQ(clash.exit_code, 2);
  EXPECT_EQ(clash.err, "imdial: " + lam + ":1: id: second prediction for 'ls-40' of method 'prograsp' (first at " + plain +
                           ":1); 50 ids of method 'prograsp' in both " + plain +
                           " and this file (name the runs apart: imdial run --label NAME, or imdial eval --labels A,B)\n");
  const std::string named = run("named.jsonl", {"--lambda", "0.5", "--label", "prograsp-l0.5"});
  EXPECT_EQ(run_imdial({"eval", plain, named, "--dataset", data}).exit_code, 0);
}

// Float noise in any number of a text: a run of 8 zeros or 8 nines after the decimal point and at
// least one more digit (403.00000000000006, 0.21341300000000002, 0.23510499999999998).
bool has_float_noise(const std::string& text) {
  for (const char* run : {"00000000", "99999999"})
    for (auto at = text.find(run); at != std::string::npos; at = text.find(run, at + 1)) {
      auto b = at;
      while (b > 0 && std::isdigit(static_cast<unsigned char>(text[b - 1]))) --b;
      const bool after_point = b > 0 && text[b - 1] == '.';
      auto e = at + 8;
      while (e < text.size() && text[e] == run[0]) ++e;
      if (after_point && e < text.size() && std::isdigit(static_cast<unsigned char>(text[e]))) return true;
    }
  return false;
}

TEST(CleanNumbers, IngestAndReplayPrintWhatWasMeantAndReproduceByteForByte) {
  TempDir dir;
  const std::string data = (dir / "d.imdial.jsonl").string();
  ASSERT_EQ(run_imdial({"ingest", "labelstudio", kExport, "-o", data, "--images", (kSample / "images").string()}).exit_code, 0);
  const std::string records = slurp(data);
  EXPECT_FALSE(has_float_noise(records)) << "a converted coordinate carries float noise";
  EXPECT_NE(records.find("[202,226,340,403]"), std::string::npos);  // 83.95833333333334 % of 480 is 403
  spit(dir / "episodes.jsonl", "{\"id\":\"ls-40\",\"box\":[202,226,340,403]}\n{\"id\":\"ls-41\",\"box\":[170,211,367,349]}\n");
  auto replay = [&](const std::string& out) {
    auto r = run_imdial({"replay", (dir / "episodes.jsonl").string(), "--dataset", data, "-o", (dir / out).string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return slurp(dir / out);
  };
  const std::string a = replay("a.jsonl"), b = replay("b.jsonl");
  EXPECT_EQ(count_of(a, "\n"), 2u);
  EXPECT_EQ(a, b) << "replay's output differs run to run";
  EXPECT_FALSE(has_float_noise(a)) << a;
  EXPECT_EQ(a.find("time_ms"), std::string::npos);
}

TEST(OptionVocabulary, ExportTakesAsForTheLayoutAndFormatForTheReport) {
  TempDir dir;
  const std::string data = (dir / "d.imdial.jsonl").string();
  ASSERT_EQ(run_imdial({"ingest", "labelstudio", kExport, "-o", data, "--images", (kSample / "images").string()}).exit_code, 0);
  auto as = run_imdial({"export", "vg", data, "-o", (dir / "as").string(), "--as", "jsonl"});
  EXPECT_EQ(as.exit_code, 0) << as.err;
  EXPECT_EQ(as.err, "");
  EXPECT_TRUE(fs::exists(dir / "as" / "unassigned_vg.jsonl")) << as.out;
  auto old = run_imdial({"export", "vg", data, "-o", (dir / "old").string(), "--format", "jsonl"});
  EXPECT_EQ(old.exit_code, 0) << old.err;
  EXPECT_EQ(old.err, "imdial: warning: --format jsonl is now --as jsonl (--format is the report format, as in every command)\n");
  EXPECT_TRUE(slurp(dir / "old" / "unassigned_vg.jsonl") == slurp(dir / "as" / "unassigned_vg.jsonl"));
  auto json = run_imdial({"export", "vg", data, "-o", (dir / "json").string(), "--as", "jsonl", "--format", "json"});
  EXPECT_EQ(json.exit_code, 0) << json.err;
  EXPECT_TRUE(json.out == slurp(dir / "json" / "export.json"));
  EXPECT_EQ(json.out.rfind("{", 0), 0u);
  auto bad = run_imdial({"export", "vg", data, "-o", (dir / "bad").string(), "--format", "yaml"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err, "imdial: --format: 'yaml': text or json (the files' layout is --as ofa-tsv|jsonl)\n");
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

TEST(OptionVocabulary, SizesInEitherCaseAndNoIgnoredOptions) {
  auto upper = run_imdial({"quantize", "--size", "640X480", "10,20,320.5,479"});
  EXPECT_EQ(upper.exit_code, 0) << upper.err;
  EXPECT_EQ(upper.out, "<bin_16> <bin_42> <bin_500> <bin_997>\n");
  TempDir dir;
  auto ignored = run_imdial({"train-baseline", "--write-synthetic", (dir / "syn").string(), "-o", (dir / "m.json").string()});
  EXPECT_EQ(ignored.exit_code, 2);
  EXPECT_EQ(ignored.err, "imdial train-baseline: error: --output excludes --write-synthetic (see --help)\n");
  EXPECT_FALSE(fs::exists(dir / "syn"));
  EXPECT_FALSE(fs::exists(dir / "m.json"));
}

// One task, two rectangles: a good one and one at x = 5000 % (a box at 32,000 px); and a
// rectangle made through the API, without original_width/height. (A size of 0 is the reader's
// error, which stops the listing: tests/data/bad/labelstudio-boxes-impossible.)
const char* kBoxesExport = R"([{"id": 7, "data": {"image": "/data/upload/1/a.png"}, "annotations": [{"id": 70, "result": [
 {"id": "good", "type": "rectanglelabels", "from_name": "box", "to_name": "img", "original_width": 640,
  "original_height": 480, "value": {"x": 10, "y": 10, "width": 20, "height": 20, "rotation": 0, "rectanglelabels": ["cup"]}},
 {"id": "far", "type": "rectanglelabels", "from_name": "box", "to_name": "img", "original_width": 640,
  "original_height": 480, "value": {"x": 5000, "y": 10, "width": 20, "height": 20, "rotation": 0, "rectanglelabels": ["cup"]}}
]}]}, {"id": 8, "data": {"image": "/data/upload/1/b.png"}, "annotations": [{"id": 80, "result": [
 {"id": "api", "type": "rectanglelabels", "from_name": "box", "to_name": "img",
  "value": {"x": 50, "y": 50, "width": 10, "height": 10, "rotation": 0, "rectanglelabels": ["cup"]}}]}]}])";

TEST(LabelStudioBoxes, ImpossibleValuesAreErrorsPerRegionAndOutputIsAtomic) {
  TempDir dir;
  spit(dir / "export.json", kBoxesExport);
  spit(dir / "old.jsonl", "old\n");
  auto r = run_imdial({"labelstudio", "boxes", (dir / "export.json").string(), "-o", (dir / "old.jsonl").string()});
  EXPECT_EQ(r.exit_code, 2);
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 2u) << r.err;
  EXPECT_EQ(lines[0], "imdial: " + (dir / "export.json").string() + ":@1: task 7: annotation 70: region far: x: 5000 "
                      "outside [0, 100] percent");
  EXPECT_EQ(lines[1], "imdial: labelstudio boxes: 2 tasks, 1 rectangle, 1 rectangle without original_width/height not "
                      "listed (give --images DIR or --size WxH); 1 error, nothing written");
  EXPECT_EQ(slurp(dir / "old.jsonl"), "old\n");
  // With the region fixed, --size gives the API's rectangle its image.
  std::string fixed = kBoxesExport;
  fixed.replace(fixed.find("\"x\": 5000"), 9, "\"x\": 50");
  spit(dir / "fixed.json", fixed);
  auto ok = run_imdial({"labelstudio", "boxes", (dir / "fixed.json").string(), "-o", (dir / "boxes.jsonl").string(),
                        "--size", "640x480"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ok.err, "imdial: labelstudio boxes: 2 tasks, 3 rectangles\n");
  EXPECT_EQ(count_of(slurp(dir / "boxes.jsonl"), "\n"), 3u);
  // Each box names the image it is drawn on.
  EXPECT_EQ(count_of(slurp(dir / "boxes.jsonl"), "\"image_ref\":\"/data/upload/1/a.png\"}"), 2u);
  EXPECT_EQ(count_of(slurp(dir / "boxes.jsonl"), "\"image_ref\":\"/data/upload/1/b.png\"}"), 1u);
}

TEST(LabelStudioBoxes, PolygonsAreCountedOrListedAsBoxes) {
  const std::string polygons = (fs::path(IMDIAL_TEST_DATA) / "labelstudio" / "json-min.json").string();
  auto counted = run_imdial({"labelstudio", "boxes", polygons});
  EXPECT_EQ(counted.exit_code, 0) << counted.err;
  EXPECT_EQ(counted.out, "");
  EXPECT_EQ(counted.err, "imdial: labelstudio boxes: 1 task, 0 rectangles, 1 polygonlabels (not rectangles)\n");
  auto boxes = run_imdial({"labelstudio", "boxes", polygons, "--polygons", "bbox"});
  EXPECT_EQ(boxes.exit_code, 0) << boxes.err;
  EXPECT_EQ(boxes.err, "imdial: labelstudio boxes: 1 task, 0 rectangles, 1 polygon as its enclosing box\n");
  EXPECT_EQ(boxes.out.rfind("{\"task\":\"87\",\"annotation\":\"22\",\"region\":\"qd1jIVAq1h\",\"from_name\":\"label\","
                            "\"polygon\":true,\"labels\":[\"Airplane\"],\"box\":[54.45079365079365,",
                            0),
            0u)
      << boxes.out;
  auto bad = run_imdial({"labelstudio", "boxes", polygons, "--polygons", "hull"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--polygons"), std::string::npos) << bad.err;
}

TEST(OptionVocabulary, ReportingCommandsTakeFormatJson) {
  TempDir dir;
  auto synth = run_imdial({"synth", "-o", (dir / "scene").string(), "--preset", "single", "--format", "json"});
  EXPECT_EQ(synth.exit_code, 0) << synth.err;
  EXPECT_EQ(synth.out.rfind("{\"output\":\"" + (dir / "scene").string() + "\",\"files\":[\"scene.pcd\",", 0), 0u) << synth.out;
  EXPECT_NE(synth.out.find("\"objects\":[{\"name\":"), std::string::npos) << synth.out;
  const std::string data = (dir / "d.imdial.jsonl").string();
  ASSERT_EQ(run_imdial({"ingest", "labelstudio", kExport, "-o", data, "--images", (kSample / "images").string()}).exit_code, 0);
  spit(dir / "episodes.jsonl", "{\"id\":\"ls-40\",\"box\":[202,226,340,403]}\n");
  auto replay = run_imdial({"replay", (dir / "episodes.jsonl").string(), "--dataset", data, "-o",
                            (dir / "g.jsonl").string(), "--format", "json"});
  EXPECT_EQ(replay.exit_code, 0) << replay.err;
  EXPECT_EQ(replay.out.rfind("{\"og\":\"full\",\"episodes\":1,\"graspable\":", 0), 0u) << replay.out;
  EXPECT_EQ(replay.err, "");
  auto to_stdout = run_imdial({"replay", (dir / "episodes.jsonl").string(), "--dataset", data, "--format", "json"});
  EXPECT_EQ(to_stdout.exit_code, 2);
  EXPECT_EQ(to_stdout.err, "imdial: --format: the JSON summary needs -o GRASPS.jsonl (stdout holds the grasp lines)\n");
  spit(dir / "export.json", kBoxesExport);
  auto boxes = run_imdial({"labelstudio", "boxes", (dir / "export.json").string(), "--size", "640x480", "-o",
                           (dir / "b.jsonl").string(), "--format", "json"});
  EXPECT_EQ(boxes.exit_code, 2);  // the x = 5000 % region
  std::string fixed = kBoxesExport;
  fixed.replace(fixed.find("\"x\": 5000"), 9, "\"x\": 50");
  spit(dir / "export.json", fixed);
  boxes = run_imdial({"labelstudio", "boxes", (dir / "export.json").string(), "--size", "640x480", "-o",
                      (dir / "b.jsonl").string(), "--format", "json"});
  EXPECT_EQ(boxes.exit_code, 0) << boxes.err;
  EXPECT_EQ(boxes.out, "{\"tasks\":2,\"rectangles\":3,\"polygons\":0,\"without_size\":0,\"other_regions\":{},\"output\":\"" +
                           (dir / "b.jsonl").string() + "\"}\n");
  ASSERT_EQ(run_imdial({"train-baseline", data, "-o", (dir / "m.json").string()}).exit_code, 0);
  auto sweep = run_imdial({"sweep", data, "--modules", "baseline:" + (dir / "m.json").string(), "--lambda", "0,1",
                           "--rounds", "1", "-o", (dir / "sweep").string(), "--format", "json"});
  EXPECT_EQ(sweep.exit_code, 0) << sweep.err;
  EXPECT_EQ(sweep.out, "{\"grid_points\":2,\"csv\":\"" + (dir / "sweep" / "sweep.csv").string() + "\",\"png\":\"" +
                           (dir / "sweep" / "sweep.png").string() + "\"}\n");
}

TEST(CleanNumbers, TheNoiseDetectorSeesNoise) {
  EXPECT_TRUE(has_float_noise("[1,403.00000000000006]"));
  EXPECT_TRUE(has_float_noise("0.23510499999999998,"));
  EXPECT_FALSE(has_float_noise("[10000000000,2.5]"));
  EXPECT_FALSE(has_float_noise("0.213413"));
}

}  // namespace
}  // namespace imdial

namespace imdial {
namespace {

// The rule of every command: a report (or a stream of lines) goes to stdout, or with -o FILE to
// that file instead, with the same bytes; the summary lines stay on stderr.
TEST(OptionVocabulary, ReportsGoToStdoutOrWithOutputToTheFile) {
  TempDir dir;
  const std::string data = (fs::path(IMDIAL_TEST_DATA) / "edges" / "one-record.imdial.jsonl").string();
  const std::vector<std::vector<std::string>> commands = {
      {"validate", data}, {"stats", data}, {"validate", data, "--format", "json"}, {"stats", data, "--format", "json"}};
  for (const auto& args : commands) {
    auto printed = run_imdial(args);
    ASSERT_EQ(printed.exit_code, 0) << args[0] << ": " << printed.err;
    ASSERT_FALSE(printed.out.empty()) << args[0];
    auto with_o = args;
    const fs::path file = dir / (args[0] + ".out");
    with_o.insert(with_o.end(), {"-o", file.string()});
    auto written = run_imdial(with_o);
    EXPECT_EQ(written.exit_code, 0) << args[0] << ": " << written.err;
    EXPECT_EQ(written.out, "") << args[0];
    EXPECT_TRUE(slurp(file) == printed.out) << args[0] << ": the file differs from what stdout shows";
  }
}

}  // namespace
}  // namespace imdial

namespace imdial {
namespace {

// A dataset copied away from its files: every command that needs the pixels says so in one line
// (and how to point at them), --image-root points at them, and `imdial relocate` rewrites the
// paths for the new place.
TEST(DatasetsThatMove, RootsOrRelocateAndNeverASilentMiss) {
  TempDir dir;
  fs::create_directories(dir / "made");
  fs::create_directories(dir / "moved" / "deeper");
  const std::string made = (dir / "made" / "d.imdial.jsonl").string();
  const std::string moved = (dir / "moved" / "deeper" / "d.imdial.jsonl").string();
  ASSERT_EQ(run_imdial({"ingest", "labelstudio", kExport, "-o", made, "--images", (kSample / "images").string()}).exit_code, 0);
  fs::copy_file(made, moved);
  const std::string root = (dir / "made").string();

  // validate: clean without --images (the paths are not opened), image-missing with them.
  EXPECT_EQ(run_imdial({"validate", moved}).exit_code, 0);
  auto images = run_imdial({"validate", moved, "--images"});
  EXPECT_EQ(images.exit_code, 1);
  EXPECT_EQ(count_of(images.out, "[image-missing]"), 50u) << images.out;
  auto rooted = run_imdial({"validate", moved, "--image-root", root});
  EXPECT_EQ(rooted.exit_code, 0) << rooted.out;
  EXPECT_NE(rooted.out.find("clean"), std::string::npos) << rooted.out;

  // export needs the pixels: one line naming the record and the way out, nothing written.
  auto exported = run_imdial({"export", "vg", moved, "-o", (dir / "ex").string()});
  EXPECT_EQ(exported.exit_code, 2);
  EXPECT_EQ(lines_of(exported.err)[0].rfind("imdial: " + moved + ":1: image.file: record 'ls-40': image '", 0), 0u)
      << exported.err;
  EXPECT_NE(exported.err.find("give --image-root DIR where they are now, or rewrite them with `imdial relocate`"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "ex"));
  EXPECT_EQ(run_imdial({"export", "vg", moved, "-o", (dir / "ex").string(), "--image-root", root}).exit_code, 0);

  // run with process modules (they get the image path): checked before the first dialogue.
  const std::string model = (dir / "m.json").string();
  ASSERT_EQ(run_imdial({"train-baseline", made, "-o", model}).exit_code, 0);
  const std::string server = "process:" + testing::shell_quote(IMDIAL_BINARY) + " module-server --backend baseline:" + model;
  auto ran = run_imdial({"run", moved, "--modules", server, "-o", (dir / "t.jsonl").string()});
  EXPECT_EQ(ran.exit_code, 2);
  EXPECT_EQ(ran.err.rfind("imdial: " + moved + ": image.file: record 'ls-40': image '", 0), 0u) << ran.err;
  EXPECT_FALSE(fs::exists(dir / "t.jsonl"));
  auto ran_rooted = run_imdial({"run", moved, "--modules", server, "-o", (dir / "t.jsonl").string(), "--image-root", root});
  EXPECT_EQ(ran_rooted.exit_code, 0) << ran_rooted.err;

  // replay: every episode says its cloud is missing; with the root, the clouds are found.
  spit(dir / "episodes.jsonl", "{\"id\":\"ls-40\",\"box\":[202,226,340,403]}\n");
  auto replayed = run_imdial({"replay", (dir / "episodes.jsonl").string(), "--dataset", moved});
  EXPECT_EQ(replayed.exit_code, 1);
  EXPECT_NE(replayed.out.find("\"failure\":\"cloud_missing\""), std::string::npos) << replayed.out;
  // ... in the words every command uses for a missing file, with the way out.
  EXPECT_NE(replayed.err.find("record 'ls-40': cloud '"), std::string::npos) << replayed.err;
  EXPECT_NE(replayed.err.find("give --cloud-root DIR"), std::string::npos) << replayed.err;
  EXPECT_NE(replayed.out.find("\"detail\":\"cloud '"), std::string::npos) << replayed.out;
  auto replay_rooted = run_imdial({"replay", (dir / "episodes.jsonl").string(), "--dataset", moved, "--image-root", root});
  EXPECT_EQ(replay_rooted.exit_code, 0) << replay_rooted.err;
  EXPECT_EQ(replay_rooted.out.find("cloud_missing"), std::string::npos) << replay_rooted.out;

  // relocate: without the root it cannot find the files; with it, the result validates with images.
  const std::string fixed = (dir / "moved" / "deeper" / "fixed.imdial.jsonl").string();
  auto refused = run_imdial({"relocate", moved, "-o", fixed});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_FALSE(fs::exists(fixed));
  auto relocated = run_imdial({"relocate", moved, "-o", fixed, "--image-root", root});
  EXPECT_EQ(relocated.exit_code, 0) << relocated.err;
  EXPECT_EQ(relocated.out, "wrote 50 records to " + fixed + "\n");
  auto clean = run_imdial({"validate", fixed, "--images"});
  EXPECT_EQ(clean.exit_code, 0) << clean.out;
  EXPECT_EQ(run_imdial({"replay", (dir / "episodes.jsonl").string(), "--dataset", fixed}).exit_code, 0);

  // A root where nothing opens images is refused, not ignored.
  auto pointless = run_imdial({"eval", (dir / "t.jsonl").string(), "--dataset", moved, "--image-root", root});
  EXPECT_EQ(pointless.exit_code, 2);
  EXPECT_EQ(pointless.err, "imdial: --image-root: only --viz opens the images: give --viz DIR, or leave --image-root out\n");
}

// -o never names a file the command reads (directly, through a symlink or a hard link), nor
// another of its outputs, and is never empty: one line, exit 2, every file as it was (checked for
// every command at once, tools/cli.cc).
TEST(OutputOverInput, RefusedForEveryCommandByTheFileItNames) {
  TempDir dir;
  const fs::path d = dir / "d.imdial.jsonl";
  auto in = run_imdial({"ingest", "labelstudio", kExport, "--images", (kSample / "images").string(), "-o", d.string()});
  ASSERT_EQ(in.exit_code, 0) << in.err;
  fs::create_symlink("d.imdial.jsonl", dir / "link.jsonl");
  fs::create_hard_link(d, dir / "hard.jsonl");
  spit(dir / "model.json", "{}");  // the checks come before anything is read
  fs::copy_file(kExport, dir / "export.json");
  fs::create_symlink("export.json", dir / "export-link.json");
  fs::create_directories(dir / "images");
  fs::copy_file(kSample / "images" / "learn0.png", dir / "images" / "learn0.png");
  const auto before = snapshot(dir.path());
  const std::string model = (dir / "model.json").string();
  const std::string link = (dir / "link.jsonl").string(), hard = (dir / "hard.jsonl").string();
  const std::string refused = "imdial: -o: the output is also an input (";
  struct Case {
    std::vector<std::string> args;
    std::string err;
  };
  const std::vector<Case> cases = {
      {{"stats", d.string(), "-o", d.string()}, refused + d.string() + "): write the output elsewhere\n"},
      {{"validate", d.string(), "-o", link}, refused + d.string() + "): write the output elsewhere\n"},
      {{"filter", link, "--where", "has_cloud", "-o", hard}, refused + link + "): write the output elsewhere\n"},
      {{"eval", d.string(), "--dataset", hard, "-o", d.string()}, refused + d.string() + "): write the output elsewhere\n"},
      {{"diff", d.string(), hard, "-o", hard}, refused + d.string() + "): write the output elsewhere\n"},
      {{"convert", d.string(), "--to", "coco", "-o", link}, refused + d.string() + "): write the output elsewhere\n"},
      {{"labelstudio", "tasks", d.string(), "--image-url", "/data/", "-o", d.string()}, refused + d.string() + "): write the output elsewhere\n"},
      {{"ingest", "labelstudio", kExport, "--images", (kSample / "images").string(), "-o", (dir / "n.jsonl").string(), "--report",
        (dir / "n.jsonl").string()},
       "imdial: -o: " + (dir / "n.jsonl").string() + " is also --report: give each output its own file\n"},
      {{"stats", d.string(), "-o", ""}, "imdial: -o: an empty file name\n"},
      // A KIND:PATH value names PATH; every output option is checked, not only -o.
      {{"run", d.string(), "--modules", "baseline:" + model, "--user", "oracle", "-o", model},
       refused + model + ", --modules): write the output elsewhere\n"},
      {{"run", d.string(), "--modules", "baseline:" + model, "--user", "oracle", "-o", (dir / "t.jsonl").string(), "--record", model},
       "imdial: --record: the output is also an input (" + model + ", --modules): write the output elsewhere\n"},
      {{"ingest", "labelstudio", (dir / "export.json").string(), "--no-images", "-o", (dir / "n.jsonl").string(), "--report",
        (dir / "export-link.json").string()},
       "imdial: --report: the output is also an input (" + (dir / "export.json").string() + "): write the output elsewhere\n"},
      // An image in a folder the command reads images from.
      {{"ingest", "labelstudio", kExport, "--images", (dir / "images").string(), "-o", (dir / "images" / "learn0.png").string()},
       "imdial: -o: " + (dir / "images" / "learn0.png").string() + " is inside --images " + (dir / "images").string() +
           " (a folder this command reads): write the output elsewhere\n"},
  };
  for (const Case& c : cases) {
    auto r = run_imdial(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args[0];
    EXPECT_EQ(r.err, c.err) << c.args[0];
    EXPECT_EQ(snapshot(dir.path()), before) << c.args[0];
  }
  // Another file is fine, and -o through a symlink writes the file it names, the link kept.
  fs::create_symlink("stats.txt", dir / "stats-link.txt");
  auto ok = run_imdial({"stats", d.string(), "-o", (dir / "stats-link.txt").string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::is_symlink(dir / "stats-link.txt"));
  EXPECT_EQ(slurp(dir / "stats.txt").rfind("records 50,", 0), 0u);
}

}  // namespace
}  // namespace imdial
