// Round trips for every writable format in the table: a new format is tested for free.
#include "imdial/converters/dataset_formats.h"

#include <gtest/gtest.h>

#include <sstream>

#include "support/test_support.h"

namespace imdial::converters {
namespace {

// Records that every format can represent: R_0 holds all regions, one round asking about the
// first candidate, R_1 = {target}.
std::vector<Record> portable_records() {
  std::vector<Record> out;
  for (int i = 0; i < 4; ++i) {
    Record r;
    r.id = "val-" + std::to_string(i);
    r.split = Split::kVal;
    r.image = {"img" + std::to_string(i % 2) + ".png", 640, 480, ""};
    for (int k = 0; k <= i; ++k)
      r.regions.push_back({{10.0 * k, 20.5 * k, 10.0 * k + 55.25, 20.5 * k + 40}, "", std::nullopt});
    for (int k = 0; k <= i; ++k) r.candidates.push_back(k);
    r.target = i / 2;
    r.utterance = "I want \"thing\" number " + std::to_string(i);
    if (i != 3) r.rounds.push_back({0, "Is it this one?", i % 2 ? "Yes" : "No, the other", {r.target}});
    r.source = {{"format", std::string("prograsp")}, {"index", std::int64_t{i}}};
    out.push_back(r);
  }
  return out;
}

class DatasetFormatRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(DatasetFormatRoundTrip, WriteReadWriteIsStableAndKeepsSharedFields) {
  const DatasetFormat* f = find_dataset_format(GetParam());
  ASSERT_NE(f, nullptr);
  FormatContext ctx;
  ctx.split = Split::kVal;
  const auto records = portable_records();
  std::ostringstream first;
  ConvertStats stats;
  ASSERT_TRUE(f->write(first, records, ctx, stats).ok());
  std::istringstream in(first.str());
  LoadedDataset back = f->read(in, "mem", ctx, stats);
  ASSERT_TRUE(back.ok()) << back.errors[0].str();
  ASSERT_EQ(back.records.size(), records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& a = records[i];
    const Record& b = back.records[i];
    EXPECT_EQ(b.utterance, a.utterance);
    EXPECT_EQ(b.regions.at(b.target).box, a.regions.at(a.target).box);
    EXPECT_EQ(b.regions.size(), a.regions.size());
    EXPECT_EQ(b.rounds.size(), a.rounds.size());
    if (!a.rounds.empty()) {
      EXPECT_EQ(b.rounds[0].question, a.rounds[0].question);
      EXPECT_EQ(b.rounds[0].answer, a.rounds[0].answer);
    }
    EXPECT_EQ(b.image.file, a.image.file);
  }
  std::ostringstream second;
  ASSERT_TRUE(f->write(second, back.records, ctx, stats).ok());
  EXPECT_EQ(second.str(), first.str());
}

// The formats with a writer (a read-only one, such as a Label Studio export, is read by its own
// tests: LabelStudioIngest.DatasetFormatRowReadsWithDefaults).
std::vector<std::string> writable_format_names() {
  std::vector<std::string> out;
  for (const auto& f : dataset_formats())
    if (f.write) out.emplace_back(f.name);
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllFormats, DatasetFormatRoundTrip, ::testing::ValuesIn(writable_format_names()),
                         [](const auto& info) { return info.param; });

TEST(DatasetFormats, TableLookupAndConvertErrors) {
  EXPECT_NE(find_dataset_format("imdial"), nullptr);
  EXPECT_EQ(find_dataset_format("datumaro"), nullptr);
  ConvertOptions o;
  o.input = "in";
  o.output = "out";
  o.from = "datumaro";
  Status s = o.check();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().str(), "--from: unknown format 'datumaro' (known: " + dataset_format_names() + ")");
}

TEST(DatasetFormats, ConvertWritesNothingOnBadInput) {
  testing::TempDir dir;
  testing::spit(dir / "bad.json", R"([{"instruction": 1}])");
  ConvertOptions o;
  o.input = dir / "bad.json";
  o.output = dir / "out.jsonl";
  o.from = "prograsp";
  ConvertReport r = convert(o);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_FALSE(std::filesystem::exists(o.output));
}

}  // namespace
}  // namespace imdial::converters
