// End-to-end: the real binary, its stdout, stderr and exit codes.
#include <gtest/gtest.h>

#include "imdial/formats/imdial_io.h"
#include "support/test_support.h"

namespace imdial {
namespace {

using testing::run_imdial;

const std::string kExample = std::string(IMDIAL_SOURCE_DIR) + "/data/examples";

TEST(Cli, HelpListsCommandsAndExitsZero) {
  auto r = run_imdial({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* name : {"convert", "quantize", "dequantize"}) EXPECT_NE(r.out.find(name), std::string::npos) << name;
  EXPECT_TRUE(r.err.empty());
  auto h = run_imdial({"convert", "--help"});
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("--from"), std::string::npos);
  EXPECT_EQ(run_imdial({"help", "quantize"}).exit_code, 0);
}

TEST(Cli, VersionAndNoArguments) {
  auto v = run_imdial({"--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out.rfind("imdial ", 0), 0u);
  EXPECT_NE(v.out.find("IM-Dial format v1"), std::string::npos);
  EXPECT_EQ(run_imdial({}).exit_code, 2);
}

// OpenCV's codecs (and their ~120 libraries) load on the first image, not at start-up: with the
// module made unloadable, commands without images still work and one that reads an image says
// what is missing, in one line, exit 3.
TEST(Cli, ImageCodecsLoadOnFirstUseAndTheirAbsenceIsNamed) {
  const std::string bogus = "/nonexistent/libimdial_image_codecs.so";
  ASSERT_EQ(setenv("IMDIAL_IMAGE_CODECS", bogus.c_str(), 1), 0);
  auto q = run_imdial({"quantize", "--size", "640x480", "10,20,320.5,479"});
  testing::TempDir tmp;
  const std::string data = std::string(IMDIAL_SOURCE_DIR) + "/tests/data/labelstudio/imdial-export.json";
  auto ingest = run_imdial({"ingest", "labelstudio", data, "-o", (tmp / "out.jsonl").string(), "--images",
                            kExample + "/images"});
  unsetenv("IMDIAL_IMAGE_CODECS");
  EXPECT_EQ(q.exit_code, 0) << q.err;
  EXPECT_EQ(ingest.exit_code, 3);
  EXPECT_EQ(testing::lines_of(ingest.err).size(), 1u) << ingest.err;
  EXPECT_NE(ingest.err.find("cannot load the image codecs module '" + bogus + "'"), std::string::npos) << ingest.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "out.jsonl"));
  // And with the module found, the same ingest works.
  auto ok = run_imdial({"ingest", "labelstudio", data, "-o", (tmp / "out.jsonl").string(), "--images",
                        kExample + "/images"});
  EXPECT_NE(ok.exit_code, 3) << ok.err;
  EXPECT_TRUE(std::filesystem::exists(tmp / "out.jsonl")) << ok.err;
}

TEST(Cli, UnknownCommandSuggestsTheClosestOne) {
  auto r = run_imdial({"convrt"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "imdial: unknown command 'convrt', did you mean 'convert'? (see imdial --help)\n");
  auto far = run_imdial({"xyzzyplugh"});
  EXPECT_EQ(far.err, "imdial: unknown command 'xyzzyplugh' (see imdial --help)\n");
}

TEST(Cli, UsageErrorsAreOneLineAndExitTwo) {
  auto r = run_imdial({"quantize", "--bogus"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(testing::lines_of(r.err).size(), 1u) << r.err;
  auto m = run_imdial({"quantize", "--size", "640x480", "--mode", "ceil", "1,2,3,4"});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_EQ(m.err, "imdial: --mode: unknown quantisation mode 'ceil' (expected round or floor)\n");
  auto s = run_imdial({"quantize", "--size", "640by480", "1,2,3,4"});
  EXPECT_EQ(s.err, "imdial: --size: '640by480' is not a size WIDTHxHEIGHT (e.g. 640x480)\n");
}

TEST(Cli, QuantizeAndDequantizeOneBox) {
  auto q = run_imdial({"quantize", "--size", "640x480", "10,20,320.5,479"});
  EXPECT_EQ(q.exit_code, 0);
  EXPECT_EQ(q.out, "<bin_16> <bin_42> <bin_500> <bin_997>\n");
  auto f = run_imdial({"quantize", "--size", "640x480", "--mode", "floor", "--format", "json", "10,20,320.5,479"});
  EXPECT_EQ(f.out, "{\"tokens\":\"<bin_15> <bin_41> <bin_500> <bin_996>\",\"bins\":[15,41,500,996],\"mode\":\"floor\",\"num_bins\":1000,\"clipped\":false}\n");
  EXPECT_EQ(f.err, "");
  auto d = run_imdial({"dequantize", "--size", "640x480", "<bin_0> <bin_999> <bin_999> <bin_0>"});
  EXPECT_EQ(d.exit_code, 0);
  EXPECT_EQ(d.out, "0,480,640,0\n");
  auto c = run_imdial({"dequantize", "--size", "999x999", "1,2,3,4"});
  EXPECT_EQ(c.out, "1,2,3,4\n");
  EXPECT_EQ(run_imdial({"dequantize", "--size", "640x480", "<bin_1000> <bin_1> <bin_1> <bin_1>"}).exit_code, 2);
}

// A box outside the image would get the edge bins (the reference writes x = 700 on a 640-wide
// image as <bin_1093>), so it is an error naming the box; --clip clips it and says so ("clipped" in
// JSON). An inverted box is an error even with --clip.
TEST(Cli, QuantizeRefusesABoxOutsideTheImageOrInverted) {
  auto q = run_imdial({"quantize", "--size", "640x480", "-5,0,700,480"});
  EXPECT_EQ(q.exit_code, 2);
  EXPECT_EQ(q.out, "");
  EXPECT_EQ(q.err, "imdial: BOX: box -5,0,700,480: reaches outside the 640x480 image (x1 -5 < 0) (--clip clips it to the image)\n");
  auto inv = run_imdial({"quantize", "--size", "640x480", "--clip", "300,0,200,480"});
  EXPECT_EQ(inv.exit_code, 2);
  EXPECT_EQ(inv.out, "");
  EXPECT_EQ(inv.err, "imdial: BOX: box 300,0,200,480: inverted (x1 300 > x2 200)\n");
  auto c = run_imdial({"quantize", "--size", "640x480", "--clip", "-5,0,700,480"});
  EXPECT_EQ(c.exit_code, 0);
  EXPECT_EQ(c.out, "<bin_0> <bin_0> <bin_999> <bin_999>\n");
  EXPECT_EQ(c.err, "imdial: warning: box -5,0,700,480 reaches outside the 640x480 image (x1 -5 < 0): clipped to 0,0,640,480 (--clip)\n");
  auto j = run_imdial({"quantize", "--size", "640x480", "--format", "json", "--clip", "-5,10,20,30"});
  EXPECT_NE(j.out.find("\"clipped\":true"), std::string::npos) << j.out;
  auto edge = run_imdial({"quantize", "--size", "640x480", "0,0,640,480"});  // the image's own corners are inside
  EXPECT_EQ(edge.exit_code, 0);
  EXPECT_EQ(edge.err, "");
}

// Comma-separated bins are four integers in 0..bins-1; anything else is one line naming the
// field, exit 2, and no box on stdout (2.5 used to be truncated to bin 2, with exit 0).
TEST(Cli, DequantizeRefusesBinsThatAreNotIntegersInRange) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"1,2.5,3,4", "imdial: bin 2.5 is not an integer\n"},
      {"1.5,2,3,4", "imdial: bin 1.5 is not an integer\n"},
      {"1,2,3,nan", "imdial: bin nan is not an integer\n"},
      {"1,2,3,1000", "imdial: bin 1000 outside 0..999\n"},
      {"-1,2,3,4", "imdial: bin -1 outside 0..999\n"},
      {"1,inf,3,4", "imdial: bin inf outside 0..999\n"},
      {"1,2,3,99999999999", "imdial: bin 99999999999 outside 0..999\n"},
  };
  for (const auto& [bins, message] : cases) {
    auto r = run_imdial({"dequantize", "--size", "640x480", bins});
    EXPECT_EQ(r.exit_code, 2) << bins;
    EXPECT_EQ(r.err, message) << bins;
    EXPECT_EQ(r.out, "") << bins;
  }
  EXPECT_EQ(run_imdial({"dequantize", "--size", "640x480", "--bins", "10", "1,2,3,10"}).err, "imdial: bin 10 outside 0..9\n");
  EXPECT_EQ(run_imdial({"dequantize", "--size", "640x480", "--bins", "10", "1,2,3,9"}).out,
            "71.11111111111111,106.66666666666666,213.33333333333331,480\n");
}

// A NaN or infinite corner has no bin: it used to print <bin_-2147483648> with exit 0.
TEST(Cli, QuantizeRefusesCornersThatAreNotFinite) {
  for (const auto& [box, message] : std::vector<std::pair<std::string, std::string>>{
           {"nan,1,2,3", "imdial: coordinate nan is not a finite number\n"},
           {"1,inf,2,3", "imdial: coordinate inf is not a finite number\n"},
           {"1,2,3,-inf", "imdial: coordinate -inf is not a finite number\n"}}) {
    auto r = run_imdial({"quantize", "--size", "640x480", box});
    EXPECT_EQ(r.exit_code, 2) << box;
    EXPECT_EQ(r.err, message) << box;
    EXPECT_EQ(r.out, "") << box;
  }
}

// Every command builds its help, with the defaults filled in from the options structs: a help
// text that marks a default the struct does not have stops the command (exit 3, internal error).
TEST(Cli, EveryCommandsHelpBuildsWithItsDefaultsFilledIn) {
  const std::string top = run_imdial({"--help"}).out;
  const auto list = top.substr(top.find("commands:\n"));
  std::vector<std::string> names;
  for (const std::string& line : testing::lines_of(list))
    if (line.rfind("  ", 0) == 0) names.push_back(line.substr(2, line.find(' ', 2) - 2));
  ASSERT_GE(names.size(), 18u) << top;
  for (const std::string& name : names) {
    auto h = run_imdial({name, "--help"});
    EXPECT_EQ(h.exit_code, 0) << name << ": " << h.err;
    EXPECT_EQ(h.err, "") << name;
    EXPECT_EQ(h.out.find("{}"), std::string::npos) << name << ":\n" << h.out;
    EXPECT_EQ(h.out.find("{:"), std::string::npos) << name << ":\n" << h.out;
  }
  // Spot checks against the structs' defaults (runtime::DialogueOptions, grasp::OgParams).
  auto run = run_imdial({"run", "--help"}).out;
  EXPECT_NE(run.find("rationality lambda in [0, 1] (default 0.9)"), std::string::npos) << run;
  EXPECT_NE(run.find("oracle (default) | dataset | terminal"), std::string::npos) << run;
  auto replay = run_imdial({"replay", "--help"}).out;
  EXPECT_NE(replay.find("gripper maximum opening, m (default 0.10, Kinova Gen3 lite)"), std::string::npos) << replay;
}

TEST(Cli, ConvertRoundTripsThePrograspExample) {
  testing::TempDir dir;
  auto a = run_imdial({"convert", "--from", "prograsp", kExample + "/prograsp_val.json", "--split", "val", "--images",
                       kExample + "/images", "-o", (dir / "val.imdial.jsonl").string()});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, "wrote 3 records (imdial) to " + (dir / "val.imdial.jsonl").string() + "\n");
  auto b = run_imdial({"convert", "--to", "prograsp", (dir / "val.imdial.jsonl").string(), "-o",
                       (dir / "back.json").string(), "--format", "json"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.out.find("\"records\":3"), std::string::npos);
  EXPECT_EQ(testing::slurp(dir / "back.json"), testing::slurp(kExample + "/prograsp_val.json"));
  // The image paths are relative to the output file, so the dataset reads from anywhere.
  EXPECT_NE(testing::slurp(dir / "val.imdial.jsonl").find("\"sha256\":\""), std::string::npos);
}

TEST(Cli, QuantizeADatasetAddsTheViewAndDequantizeAppliesIt) {
  testing::TempDir dir;
  const std::string ds = (dir / "val.imdial.jsonl").string();
  ASSERT_EQ(run_imdial({"convert", "--from", "prograsp", kExample + "/prograsp_val.json", "-o", ds}).exit_code, 0);
  auto q = run_imdial({"quantize", ds, "-o", (dir / "q.jsonl").string()});
  ASSERT_EQ(q.exit_code, 0) << q.err;
  const std::string text = testing::slurp(dir / "q.jsonl");
  // [60,180,140,330] on 640x480: 60/640*999 = 93.66, 180/480*999 = 374.6, 140/640*999 = 218.5, 330/480*999 = 686.8
  EXPECT_NE(text.find("\"bins\":[94,375,219,687]"), std::string::npos) << text;
  EXPECT_NE(text.find("\"quant\":{\"bins\":1000,\"mode\":\"round\"}"), std::string::npos);
  auto d = run_imdial({"dequantize", (dir / "q.jsonl").string(), "-o", (dir / "d.jsonl").string()});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_EQ(testing::slurp(dir / "d.jsonl").find("\"quant\""), std::string::npos);
  auto again = run_imdial({"dequantize", (dir / "d.jsonl").string(), "-o", (dir / "e.jsonl").string()});
  EXPECT_EQ(again.exit_code, 2);
  // Every record is reported, each on its own line.
  const std::string msg = ": quant: no quantised view (the record has no quant field)\n";
  const std::string d_path = "imdial: " + (dir / "d.jsonl").string();
  EXPECT_EQ(again.err, d_path + ":1" + msg + d_path + ":2" + msg + d_path + ":3" + msg);
  EXPECT_FALSE(std::filesystem::exists(dir / "e.jsonl"));
}

// A dataset ingested with --no-images (the sample's export: Label Studio local-files references):
// every command that needs pixels says in one line that the image (or cloud) is not local and how
// to point at it, and works once pointed.
TEST(NoImages, CommandsThatNeedPixelsSayTheImageIsNotLocalAndHowToPointAtIt) {
  namespace fs = std::filesystem;
  testing::TempDir dir;
  const fs::path sample = fs::path(IMDIAL_SOURCE_DIR) / "data" / "sample";
  const std::string d = (dir / "d.imdial.jsonl").string();
  auto in = run_imdial({"ingest", "labelstudio", (sample / "labelstudio-export.json").string(), "--no-images", "-o", d});
  ASSERT_EQ(in.exit_code, 0) << in.err;
  const std::string image = "'/data/local-files/?d=imdial-sample/images/learn0.png' is a Label Studio reference, not a local file";
  const std::string first = d + ":1: image.file: record 'ls-40': image " + image + " (ingested with --no-images): give --image-root DIR, the folder holding them";
  const std::string images = (sample / "images").string();

  // validate --images: a finding per record (exit 1); clean under --image-root.
  auto v = run_imdial({"validate", d, "--images"});
  EXPECT_EQ(v.exit_code, 1);
  EXPECT_EQ(testing::lines_of(v.out).at(0).rfind(d + ":1: error [image-missing] record 'ls-40' image.file: image " + image +
                                                     " (ingested with --no-images): give --image-root DIR, the folder holding them (fix: ",
                                                 0),
            0u)
      << v.out;
  auto vr = run_imdial({"validate", d, "--images", "--image-root", images});
  EXPECT_EQ(vr.exit_code, 0) << vr.out;

  // export: one line, exit 2, nothing written; under --image-root the files.
  auto e = run_imdial({"export", "all", d, "-o", (dir / "train").string()});
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_EQ(e.err, "imdial: " + first + "\n");
  EXPECT_FALSE(fs::exists(dir / "train"));
  EXPECT_EQ(run_imdial({"export", "all", d, "-o", (dir / "train").string(), "--image-root", images}).exit_code, 0);

  // replay --viz draws the cloud's colours: its clouds are references too, said per episode.
  std::string episodes;
  for (const Record& r : read_imdial_file(d).records)
    episodes += "{\"id\":\"" + r.id + "\",\"box\":[" + to_string(r.regions.at(r.target).box) + "]}\n";
  testing::spit(dir / "t.jsonl", episodes);
  const std::string t = (dir / "t.jsonl").string();
  auto rp = run_imdial({"replay", t, "--dataset", d, "-o", (dir / "g.jsonl").string(), "--viz", (dir / "viz").string()});
  EXPECT_EQ(rp.exit_code, 1);
  EXPECT_EQ(testing::lines_of(rp.err).at(1),
            "imdial: " + t + ":1: id: record 'ls-40': cloud '/data/local-files/?d=imdial-sample/scenes/learn0.pcd' is a Label Studio "
            "reference, not a local file (ingested with --no-images): give --cloud-root DIR, the folder holding them")
      << rp.err;
  EXPECT_FALSE(fs::exists(dir / "viz"));
  auto rr = run_imdial({"replay", t, "--dataset", d, "-o", (dir / "g.jsonl").string(), "--viz", (dir / "viz").string(),
                        "--cloud-root", (sample / "scenes").string()});
  EXPECT_EQ(rr.exit_code, 0) << rr.err;
  EXPECT_TRUE(fs::is_regular_file(dir / "viz" / "ls-40.png"));

  // annotate: refused at the start, in the same line.
  if (IMDIAL_TEST_WITH_ANNOTATOR) {
    auto a = run_imdial({"annotate", d, "--images", images, "--port", "0"});
    EXPECT_EQ(a.exit_code, 2);
    EXPECT_EQ(a.err, "imdial: " + first + "\n");
  }
}

}  // namespace
}  // namespace imdial
