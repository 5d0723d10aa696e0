// End-to-end: imdial validate / split / stats as a user runs them (stdout, stderr, exit codes).
#include <gtest/gtest.h>

#include <cstdlib>

#include "fixtures.h"
#include "imdial/formats/imdial_io.h"
#include "support/test_support.h"

namespace imdial::validators {
namespace {

using imdial::testing::lines_of;
using imdial::testing::run_imdial;
using testing::good_record;

class ValidateCli : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::vector<Record>& records) {
    const auto p = tmp_ / name;
    EXPECT_TRUE(write_imdial_file(p, records).ok());
    return p.string();
  }
  imdial::testing::TempDir tmp_;
};

TEST_F(ValidateCli, CleanFileExitsZero) {
  auto r = run_imdial({"validate", write("ok.imdial.jsonl", {good_record()})});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("1 record in 1 file"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("clean"), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(ValidateCli, FindingsExitOneWithOneLineEach) {
  Record bad = good_record("val-0002");
  bad.regions[1].box = {260, 210, 200, 330};
  bad.utterance = "I want a coke";
  const auto file = write("bad.imdial.jsonl", {good_record(), bad});
  auto r = run_imdial({"validate", file});
  EXPECT_EQ(r.exit_code, 1);
  auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_EQ(lines[0].rfind(file + ":2: error [box-order] record 'val-0002' regions[1].box: ", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind(file + ":2: error [names-category] record 'val-0002' utterance: ", 0), 0u) << lines[1];
  EXPECT_NE(lines[2].find("2 errors, 0 warnings"), std::string::npos);

  auto only = run_imdial({"validate", "--only", "names-category", file});
  EXPECT_EQ(only.exit_code, 1);
  EXPECT_EQ(lines_of(only.out).size(), 2u) << only.out;
  auto skip = run_imdial({"validate", "--skip", "names-category,box-order", file});
  EXPECT_EQ(skip.exit_code, 0) << skip.out;

  auto json = run_imdial({"validate", "--format", "json", file});
  EXPECT_EQ(json.exit_code, 1);
  EXPECT_EQ(json.out.rfind("{\"files\":[", 0), 0u) << json.out;
  EXPECT_NE(json.out.find("\"rule\":\"box-order\",\"severity\":\"error\",\"file\":\"" + file + "\",\"line\":2,"
                          "\"record\":\"val-0002\",\"field\":\"regions[1].box\""),
            std::string::npos)
      << json.out;
}

TEST_F(ValidateCli, StrictCountsWarnings) {
  Record w = good_record();
  w.regions[0].category = "";
  const auto file = write("warn.imdial.jsonl", {w});
  EXPECT_EQ(run_imdial({"validate", file}).exit_code, 0);
  auto strict = run_imdial({"validate", "--strict", file});
  EXPECT_EQ(strict.exit_code, 1);
  EXPECT_NE(strict.out.find("warning [target-category-missing]"), std::string::npos) << strict.out;
}

TEST_F(ValidateCli, UnreadableInputAndUsageErrorsExitTwo) {
  auto missing = run_imdial({"validate", (tmp_ / "nope.jsonl").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, "imdial: " + (tmp_ / "nope.jsonl").string() + ": no such file\n");
  auto typo = run_imdial({"validate", "--only", "box-ordr", write("ok.jsonl", {good_record()})});
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_EQ(typo.err, "imdial: --only: unknown rule 'box-ordr', did you mean 'box-order'?\n");
  auto images = run_imdial({"validate", "--only", "image-size", (tmp_ / "ok.jsonl").string()});
  EXPECT_EQ(images.exit_code, 2);
  EXPECT_EQ(lines_of(images.err).size(), 1u);
}

TEST_F(ValidateCli, SchemaErrorsAreFindings) {
  const auto file = (tmp_ / "broken.jsonl").string();
  imdial::testing::spit(file, format_imdial_record(good_record()) + "\n{\"imdial\":1,\n");
  auto r = run_imdial({"validate", file});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out.rfind(file + ":2: error [schema]", 0), 0u) << r.out;
}

TEST_F(ValidateCli, ListRulesPrintsTheCatalogue) {
  auto r = run_imdial({"validate", "--list-rules"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(lines_of(r.out).size(), rules().size());
  EXPECT_NE(r.out.find("answer-polarity"), std::string::npos);
  // The columns are aligned: every rule's summary starts at the same offset.
  std::size_t column = std::string::npos;
  const auto lines = lines_of(r.out);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string_view summary = rules()[i].summary;
    const std::size_t at = lines[i].size() - summary.size();
    ASSERT_EQ(lines[i].substr(at), summary) << lines[i];
    if (column == std::string::npos) column = at;
    EXPECT_EQ(at, column) << lines[i];
  }
}

TEST_F(ValidateCli, DataDirComesFromTheEnvironment) {
  const auto file = write("ok.jsonl", {good_record()});
  ::setenv("IMDIAL_DATA_DIR", tmp_.path().c_str(), 1);  // no words/ there
  auto r = run_imdial({"validate", file});
  ::unsetenv("IMDIAL_DATA_DIR");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("words/yes.txt"), std::string::npos) << r.err;
}

TEST_F(ValidateCli, SplitThenValidateTheSplits) {
  std::vector<Record> records;
  for (int i = 0; i < 40; ++i) {
    Record r = good_record("d" + std::to_string(i), Split::kUnassigned, "images/i" + std::to_string(i / 2) + ".png");
    r.regions[0].category = i % 4 ? "banana" : "stapler";
    records.push_back(r);
  }
  const auto input = write("all.imdial.jsonl", records);
  auto a = run_imdial({"split", input, "-o", (tmp_ / "a").string(), "--seed", "3", "--val", "0.25"});
  ASSERT_EQ(a.exit_code, 0) << a.out << a.err;
  EXPECT_NE(a.out.find("train: "), std::string::npos) << a.out;
  auto b = run_imdial({"split", input, "-o", (tmp_ / "b").string(), "--seed", "3", "--val", "0.25"});
  ASSERT_EQ(b.exit_code, 0);
  for (const char* f : {"train.imdial.jsonl", "val.imdial.jsonl", "manifest.json"})
    EXPECT_EQ(imdial::testing::slurp(tmp_ / "a" / f), imdial::testing::slurp(tmp_ / "b" / f)) << f;
  auto v = run_imdial({"validate", (tmp_ / "a/train.imdial.jsonl").string(), (tmp_ / "a/val.imdial.jsonl").string()});
  EXPECT_EQ(v.exit_code, 0) << v.out;
  EXPECT_NE(v.out.find("40 records in 2 files"), std::string::npos) << v.out;

  // Without --seed: the default seed, named in the report, and the same files as --seed 0.
  auto unseeded = run_imdial({"split", input, "-o", (tmp_ / "c").string()});
  EXPECT_EQ(unseeded.exit_code, 0) << unseeded.err;
  EXPECT_NE(unseeded.out.find("seed: 0 (the same input and seed give the same files)\n"), std::string::npos) << unseeded.out;
  auto zero = run_imdial({"split", input, "-o", (tmp_ / "z").string(), "--seed", "0"});
  EXPECT_EQ(zero.exit_code, 0) << zero.err;
  EXPECT_EQ(imdial::testing::slurp(tmp_ / "c" / "train.imdial.jsonl"), imdial::testing::slurp(tmp_ / "z" / "train.imdial.jsonl"));
  auto both = run_imdial({"split", input, "-o", (tmp_ / "c").string(), "--seed", "1", "--unseen-fraction", "0.2",
                          "--unseen-categories", input});
  EXPECT_EQ(both.exit_code, 2);
}

TEST_F(ValidateCli, StatsTextJsonAndPlots) {
  const auto file = write("d.imdial.jsonl", {good_record(), good_record("val-0002")});
  auto t = run_imdial({"stats", file});
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_EQ(t.out.rfind("records 2, images 1", 0), 0u) << t.out;
  auto j = run_imdial({"stats", "--format", "json", "--plots", (tmp_ / "plots").string(), file});
  EXPECT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(j.out.rfind("{\"records\":2,", 0), 0u) << j.out;
  EXPECT_TRUE(std::filesystem::exists(tmp_ / "plots/categories.png"));
  auto missing = run_imdial({"stats", (tmp_ / "nope").string()});
  EXPECT_EQ(missing.exit_code, 2);
}

}  // namespace
}  // namespace imdial::validators
