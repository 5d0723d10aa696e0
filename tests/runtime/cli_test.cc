// End-to-end: the real imdial binary.
#include <gtest/gtest.h>

#include "fixtures.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/image.h"

namespace imdial::runtime {
namespace {

using testing::make_temp_dir;
using testing::run_binary;

std::size_t lines_of(const std::filesystem::path& p) {
  auto t = read_input(p, "a file");
  return t.ok() ? static_cast<std::size_t>(std::count(t->begin(), t->end(), '\n')) : 0;
}

TEST(Cli, TrainRunAndServeEndToEnd) {
  auto dir = make_temp_dir();
  int rc = -1;
  std::string out = run_binary("train-baseline --write-synthetic " + dir.string() + " --train-count 120 --val-count 15", &rc);
  ASSERT_EQ(rc, 0) << out;
  const std::string model = (dir / "model.json").string(), val = (dir / "val.imdial.jsonl").string();
  out = run_binary("train-baseline " + (dir / "train.imdial.jsonl").string() + " -o " + model + " --val " + val, &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("val: 15 records"), std::string::npos) << out;
  out = run_binary("run " + val + " --modules baseline:" + model + " --oracle-hint -o " + (dir / "a.jsonl").string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("wrote 15 traces"), std::string::npos) << out;
  EXPECT_EQ(lines_of(dir / "a.jsonl"), 15u);
  // The same run through the module server as a child process.
  const std::string server = std::string("process:'") + IMDIAL_BINARY + "' module-server --backend baseline:" + model;
  out = run_binary("run " + val + " --modules \"" + server + "\" --oracle-hint -o " + (dir / "b.jsonl").string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  auto a = *read_input(dir / "a.jsonl", "a file"), b = *read_input(dir / "b.jsonl", "a file");
  const std::string from = "\"modules\":\"baseline:" + model + "\"", to = "\"modules\":\"" + server + "\"";
  for (std::size_t p = 0; (p = a.find(from, p)) != std::string::npos; p += to.size()) a.replace(p, from.size(), to);
  EXPECT_EQ(a, b);
  for (const char* method : {"silent", "gdh"}) {
    out = run_binary("run " + val + " --modules baseline:" + model + " --method " + method + " -o " + (dir / "m.jsonl").string(), &rc);
    EXPECT_EQ(rc, 0) << method << ": " << out;
    EXPECT_NE(read_input(dir / "m.jsonl", "a file")->find(std::string("\"method\":\"") + method + "\""), std::string::npos);
  }
}

TEST(Cli, BadInputIsOneLineAndExitTwo) {
  auto dir = make_temp_dir();
  int rc = -1;
  ASSERT_TRUE(write_synthetic_splits(dir, 1, 5, 5, false).ok());
  const std::string val = (dir / "val.imdial.jsonl").string();
  for (const std::string& args : {"run " + val + " --modules nonsense -o " + (dir / "x.jsonl").string(),
                                   "run " + val + " --modules baseline:" + (dir / "missing.json").string() + " -o x.jsonl",
                                   "run " + val + " --modules baseline:m --lambda 2 -o x.jsonl",
                                   "run " + val + " --modules baseline:m --strategy best -o x.jsonl",
                                   "run " + val + " --modules baseline:m --merge-iou 0.9 --no-merge -o x.jsonl",
                                   "run " + val + " --modules baseline:m --iou half -o x.jsonl",
                                   "sweep " + val + " --modules baseline:m --iou half -o " + (dir / "x.jsonl").string(),
                                   "run " + val + " --modules process:false -o x.jsonl"}) {
    std::string out = run_binary(args, &rc);
    EXPECT_EQ(rc, 2) << args << ": " << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << args << ": " << out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.jsonl"));
}

// The paper's setting by default, printed in every trace: no merging (the reference appends
// every proposal), the reference's float32 IoU; each departure is a named switch.
TEST(Cli, TracesSayTheSettingsAndTheDefaultsAreTheReferences) {
  auto dir = make_temp_dir();
  int rc = -1;
  const testing::TrainedBaseline trained = testing::train_synthetic(dir, 60, 4);  // in process: the CLI is what is tested
  const std::string model = trained.model.string(), val = trained.val.string();
  auto settings_of = [&](const std::string& flags) {
    const auto traces = dir / "t.jsonl";
    std::string o = run_binary("run " + val + " --modules baseline:" + model + " " + flags + " -o " + traces.string(), &rc);
    EXPECT_EQ(rc, 0) << flags << ": " << o;
    auto read = read_input(traces, "a file");
    const std::string text = read.ok() ? *read : std::string();
    const auto at = text.find("\"settings\":");
    return at == std::string::npos ? std::string() : text.substr(at, text.find('}', at) - at + 1);
  };
  const std::string defaults = settings_of("");
  EXPECT_NE(defaults.find("\"merge_iou\":null"), std::string::npos) << defaults;
  EXPECT_NE(defaults.find("\"iou\":\"float32\""), std::string::npos) << defaults;
  EXPECT_EQ(settings_of("--no-merge"), defaults);
  const std::string merged = settings_of("--merge-iou 0.9 --iou double");
  EXPECT_NE(merged.find("\"merge_iou\":0.9"), std::string::npos) << merged;
  EXPECT_NE(merged.find("\"iou\":\"double\""), std::string::npos) << merged;
}

TEST(Cli, TerminalDialogueDrawsTheScene) {
  auto dir = make_temp_dir();
  auto t = testing::train_synthetic(dir, 80, 3, true);
  int rc = -1;
  const std::string out = run_binary("run " + t.val.string() + " --modules baseline:" + t.model.string() +
                                         " --user terminal --id syn-val-1 --rounds 2 -o " + (dir / "live.jsonl").string(),
                                     &rc, "No, I want the banana.\nyes\n");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("robot (round 1"), std::string::npos) << out;
  EXPECT_NE(out.find("robot (round 2"), std::string::npos) << out;
  EXPECT_EQ(lines_of(dir / "live.jsonl"), 1u);
  auto info = read_image_info(dir / "live.png");
  ASSERT_TRUE(info.ok()) << info.error().str();
  EXPECT_EQ(info->size.width, 640);
  EXPECT_GT(info->size.height, 480);  // the dialogue caption below the image
  EXPECT_NE(read_input(dir / "live.jsonl", "a file")->find("No, I want the banana."), std::string::npos);
}

}  // namespace
}  // namespace imdial::runtime
