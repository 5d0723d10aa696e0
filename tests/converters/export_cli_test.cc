// imdial export end to end: the real binary, its stdout, stderr and exit codes.
#include <gtest/gtest.h>

#include <filesystem>

#include "imdial/converters/dataset_formats.h"
#include "support/test_support.h"

namespace imdial::converters {
namespace {

namespace fs = std::filesystem;
using namespace imdial::testing;  // run_imdial, slurp, TempDir

const fs::path kData = fs::path(IMDIAL_TEST_DATA) / "export";

// temp/data/val.imdial.jsonl over temp/data/images/ (the layout the jsonl goldens' image paths assume).
fs::path val_dataset(const TempDir& tmp) {
  const fs::path data = tmp / "data";
  fs::create_directories(data / "images");
  for (const char* img : {"kitchen.png", "desk.jpg"}) fs::copy_file(kData / "images" / img, data / "images" / img);
  auto r = run_imdial({"convert", "--from", "prograsp", (kData / "prograsp_val.json").string(), "--split", "val",
                       "--images", (data / "images").string(), "-o", (data / "val.imdial.jsonl").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return data / "val.imdial.jsonl";
}

TEST(ExportCli, CompatReferenceWritesTheGoldenFiles) {
  TempDir tmp;
  const fs::path ds = val_dataset(tmp);
  auto r = run_imdial({"export", "all", ds.string(), "-o", (tmp / "out").string(), "--compat", "reference"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("val_vg.tsv  6 rows"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("images read 2"), std::string::npos) << r.out;
  for (const char* f : {"val_vg.tsv", "val_questioner.tsv", "val_answerer.tsv", "val_common.tsv"})
    EXPECT_TRUE(slurp(tmp / "out" / f) == slurp(kData / "golden" / "compat" / f)) << f;
  EXPECT_TRUE(fs::exists(tmp / "out" / "export.json"));
}

TEST(ExportCli, DefaultModeWarnsAboutRepairs) {
  TempDir tmp;
  const fs::path ds = val_dataset(tmp);
  auto r = run_imdial({"export", "vg", ds.string(), "-o", (tmp / "out").string(), "--as", "jsonl", "--quant",
                       "floor"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("imdial: warning: 1 tabs or line breaks"), std::string::npos) << r.err;
  EXPECT_TRUE(slurp(tmp / "out" / "val_vg.jsonl") == slurp(kData / "golden" / "jsonl-floor" / "val_vg.jsonl"));
  EXPECT_FALSE(fs::exists(tmp / "out" / "val_common.jsonl"));  // only the module asked for
}

TEST(ExportCli, UsageAndInputErrorsExitTwoWithOneLine) {
  TempDir tmp;
  auto bad_module = run_imdial({"export", "vgg", "x.jsonl", "-o", (tmp / "out").string()});
  EXPECT_EQ(bad_module.exit_code, 2);
  EXPECT_EQ(testing::lines_of(bad_module.err).size(), 1u);
  EXPECT_NE(bad_module.err.find("unknown module 'vgg'"), std::string::npos) << bad_module.err;
  auto missing = run_imdial({"export", "all", (tmp / "none.jsonl").string(), "-o", (tmp / "out").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.jsonl: no such file"), std::string::npos) << missing.err;
  auto prompts = run_imdial({"export", "all", (tmp / "none.jsonl").string(), "-o", (tmp / "out").string(),
                             "--prompts", (tmp / "p.json").string()});
  EXPECT_EQ(prompts.exit_code, 2);
  EXPECT_NE(prompts.err.find("p.json"), std::string::npos) << prompts.err;
  auto format = run_imdial({"export", "all", "x", "-o", "y", "--format", "csv"});
  EXPECT_EQ(format.exit_code, 2);
  EXPECT_NE(format.err.find("--format"), std::string::npos) << format.err;
}

}  // namespace
}  // namespace imdial::converters
