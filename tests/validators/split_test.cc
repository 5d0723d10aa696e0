// imdial split: the invariants (no image in two splits, held-out categories absent from train,
// determinism, validate passes on what it writes) on a synthetic dataset made here.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "fixtures.h"
#include "imdial/formats/hash.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/validators/split.h"
#include "support/test_support.h"

namespace imdial::validators {
namespace {

const std::vector<std::string> kCategories = {"cup",    "banana", "stapler", "scissors", "remote control",
                                              "candle", "sponge", "battery", "notebook", "toothbrush"};

// `images` images with 1..3 dialogues each; every dialogue's target has one of kCategories and a
// distractor of another. Half the images carry a sha256.
std::vector<Record> synthetic(int images, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Record> out;
  int id = 0;
  for (int i = 0; i < images; ++i) {
    const std::string file = "images/img_" + std::to_string(i) + ".png";
    const int dialogues = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < dialogues; ++k) {
      Record r = testing::good_record("d" + std::to_string(id++), Split::kUnassigned, file);
      if (i % 2 == 0) r.image.sha256 = sha256_hex(file);
      const std::size_t t = rng() % kCategories.size();
      const std::size_t o = (t + 1 + rng() % (kCategories.size() - 1)) % kCategories.size();
      r.regions[0].category = kCategories[t];
      r.regions[1].category = kCategories[o];
      r.utterance = "I need something, please (" + std::to_string(k) + ")";
      out.push_back(r);
    }
  }
  return out;
}

struct Written {
  std::vector<Record> records;
  std::map<std::string, std::string> bytes;  // file name -> content
};

Written read_back(const std::filesystem::path& dir) {
  Written w;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    w.bytes[e.path().filename().string()] = imdial::testing::slurp(e.path());
    if (e.path().extension() == ".jsonl") {
      auto d = read_imdial_file(e.path());
      EXPECT_TRUE(d.ok());
      for (auto& r : d.records) w.records.push_back(std::move(r));
    }
  }
  return w;
}

class SplitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    input_ = tmp_ / "all.imdial.jsonl";
    ASSERT_TRUE(write_imdial_file(input_, synthetic(120, 11)).ok());
  }
  SplitOptions options(const std::string& out) {
    SplitOptions o;
    o.input = input_;
    o.output_dir = tmp_ / out;
    o.seed = 7;
    o.val = 0.2;
    o.test_seen = 0.1;
    o.data_dir = testing::kDataDir;
    return o;
  }
  imdial::testing::TempDir tmp_;
  std::filesystem::path input_;
};

TEST_F(SplitTest, AnImageNeverLandsInTwoSplits) {
  auto rep = split_dataset(options("out"));
  ASSERT_TRUE(rep.ok()) << rep.error().str();
  ASSERT_TRUE(rep->written()) << format_split_text(*rep);
  auto w = read_back(tmp_ / "out");
  EXPECT_EQ(w.records.size(), read_imdial_file(input_).records.size());  // nothing dropped
  std::map<std::string, std::set<Split>> splits_of;
  for (const auto& r : w.records) splits_of[r.image.sha256.empty() ? std::filesystem::path(r.image.file).filename().string()
                                                                   : r.image.sha256].insert(r.split);
  for (const auto& [image, splits] : splits_of) EXPECT_EQ(splits.size(), 1u) << image;
  std::set<Split> used;
  for (const auto& r : w.records) used.insert(r.split);
  EXPECT_EQ(used, (std::set<Split>{Split::kTrain, Split::kVal, Split::kTestSeen}));
}

TEST_F(SplitTest, SplitsAreStratifiedByCategory) {
  auto rep = split_dataset(options("out"));
  ASSERT_TRUE(rep.ok() && rep->written());
  std::map<std::string, std::map<Split, int>> counts;
  for (const auto& r : read_back(tmp_ / "out").records) counts[r.regions[r.target].category][r.split]++;
  for (const auto& [cat, by] : counts) {
    int total = 0;
    for (const auto& [s, n] : by) total += n;
    ASSERT_GE(total, 10) << cat;
    // Each category reaches train and val, near the requested shares.
    EXPECT_GT(by.count(Split::kTrain) ? by.at(Split::kTrain) : 0, total / 2) << cat;
    EXPECT_GE(by.count(Split::kVal) ? by.at(Split::kVal) : 0, 1) << cat;
  }
}

TEST_F(SplitTest, SameInputAndSeedGiveByteIdenticalFiles) {
  auto a = split_dataset(options("a"));
  auto b = split_dataset(options("b"));
  ASSERT_TRUE(a.ok() && b.ok());
  auto wa = read_back(tmp_ / "a"), wb = read_back(tmp_ / "b");
  EXPECT_EQ(wa.bytes, wb.bytes);
  EXPECT_TRUE(wa.bytes.count("manifest.json"));
  EXPECT_TRUE(wa.bytes.count("train.imdial.jsonl"));
  auto other = options("c");
  other.seed = 8;
  ASSERT_TRUE(split_dataset(other).ok());
  EXPECT_NE(read_back(tmp_ / "c").bytes.at("train.imdial.jsonl"), wa.bytes.at("train.imdial.jsonl"));
}

TEST_F(SplitTest, HeldOutCategoriesAreAbsentFromTrain) {
  auto o = options("out");
  imdial::testing::spit(tmp_ / "unseen.txt", "# held out\nStapler\ncandle  # comment\n");
  o.unseen_categories_file = tmp_ / "unseen.txt";
  auto rep = split_dataset(o);
  ASSERT_TRUE(rep.ok()) << rep.error().str();
  ASSERT_TRUE(rep->written()) << format_split_text(*rep);
  EXPECT_EQ(rep->unseen_categories, (std::vector<std::string>{"candle", "stapler"}));
  std::size_t unseen = 0;
  for (const auto& r : read_back(tmp_ / "out").records) {
    if (r.split == Split::kTrain) {
      for (const auto& g : r.regions) EXPECT_TRUE(g.category != "stapler" && g.category != "candle") << r.id;
    }
    if (r.split == Split::kTestUnseen) {
      ++unseen;
      const auto& c = r.regions[r.target].category;
      EXPECT_TRUE(c == "stapler" || c == "candle") << r.id;
    }
  }
  EXPECT_GT(unseen, 0u);
}

TEST_F(SplitTest, UnseenFractionDrawsCategoriesWithTheSeed) {
  auto o = options("out");
  o.unseen_fraction = 0.2;
  auto rep = split_dataset(o);
  ASSERT_TRUE(rep.ok() && rep->written());
  EXPECT_EQ(rep->unseen_categories.size(), 2u);  // 20 % of 10
  auto o2 = options("same");
  o2.unseen_fraction = 0.2;
  auto rep2 = split_dataset(o2);
  ASSERT_TRUE(rep2.ok());
  EXPECT_EQ(rep2->unseen_categories, rep->unseen_categories);
}

TEST_F(SplitTest, ValidatePassesOnEverySplitWritten) {
  auto o = options("out");
  o.unseen_fraction = 0.3;
  auto rep = split_dataset(o);
  ASSERT_TRUE(rep.ok() && rep->written());
  ValidateOptions v;
  v.data_dir = testing::kDataDir;
  for (const auto& p : rep->parts) v.inputs.push_back(p.file);
  ASSERT_GE(v.inputs.size(), 3u);
  auto all = validate(v);
  ASSERT_TRUE(all.ok()) << all.error().str();
  EXPECT_EQ(all->errors, 0u) << format_report_text(*all);
  EXPECT_EQ(all->exit_code(false), ExitCode::kOk);
  for (const auto& p : rep->parts) {  // and each file on its own
    ValidateOptions one = v;
    one.inputs = {p.file};
    auto r = validate(one);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->errors, 0u) << format_report_text(*r);
  }
}

TEST_F(SplitTest, ImagePathsAreRebasedToTheOutputFolder) {
  auto o = options("deeper/out");
  auto rep = split_dataset(o);
  ASSERT_TRUE(rep.ok() && rep->written());
  auto d = read_imdial_file(rep->parts[0].file);
  ASSERT_FALSE(d.records.empty());
  EXPECT_EQ(d.records[0].image.file.rfind("../../images/img_", 0), 0u) << d.records[0].image.file;
}

// Splitting again into the same folder leaves one split there: the files of an earlier split's
// manifest that this one does not write are removed (a stale test-seen would leak into the others).
TEST_F(SplitTest, ASecondSplitIntoTheFolderRemovesTheEarliersStaleFiles) {
  ASSERT_TRUE(split_dataset(options("out")).ok());
  ASSERT_TRUE(std::filesystem::exists(tmp_ / "out" / "test-seen.imdial.jsonl"));
  imdial::testing::spit(tmp_ / "out" / "notes.imdial.jsonl", "mine");  // not the split's: left alone
  SplitOptions again = options("out");
  again.test_seen = 0;
  auto rep = split_dataset(again);
  ASSERT_TRUE(rep.ok()) << rep.error().str();
  EXPECT_FALSE(std::filesystem::exists(tmp_ / "out" / "test-seen.imdial.jsonl"));
  ASSERT_EQ(rep->removed.size(), 1u);
  EXPECT_EQ(rep->removed[0], tmp_ / "out" / "test-seen.imdial.jsonl");
  EXPECT_NE(format_split_text(*rep).find("removed " + (tmp_ / "out" / "test-seen.imdial.jsonl").string()), std::string::npos);
  EXPECT_EQ(imdial::testing::slurp(tmp_ / "out" / "notes.imdial.jsonl"), "mine");
  for (const SplitPart& p : rep->parts) EXPECT_TRUE(std::filesystem::exists(p.file));
}

TEST_F(SplitTest, ManifestCountsSeedAndInputHash) {
  auto rep = split_dataset(options("out"));
  ASSERT_TRUE(rep.ok() && rep->written());
  const std::string m = imdial::testing::slurp(rep->manifest);
  EXPECT_NE(m.find("\"input_sha256\":\"" + sha256_file(input_).value() + "\""), std::string::npos) << m;
  EXPECT_NE(m.find("\"seed\":7"), std::string::npos);
  std::size_t total = 0;
  for (const auto& p : rep->parts) {
    auto d = read_imdial_file(p.file);
    EXPECT_EQ(d.records.size(), p.records);
    EXPECT_NE(m.find("\"" + std::string(to_string(p.split)) + "\":{\"file\":\"" + p.file.filename().string() +
                     "\",\"records\":" + std::to_string(p.records)),
              std::string::npos)
        << m;
    total += p.records;
  }
  EXPECT_EQ(total, read_imdial_file(input_).records.size());
}

TEST_F(SplitTest, ClutteredRecordsKeepTheirSplit) {
  auto records = synthetic(40, 3);
  records[0].split = Split::kTestCluttered;
  ASSERT_TRUE(write_imdial_file(input_, records).ok());
  auto rep = split_dataset(options("out"));
  ASSERT_TRUE(rep.ok() && rep->written());
  bool found = false;
  for (const auto& r : read_back(tmp_ / "out").records)
    if (r.id == records[0].id) {
      found = true;
      EXPECT_EQ(r.split, Split::kTestCluttered);
    }
  EXPECT_TRUE(found);
}

TEST_F(SplitTest, RefusesToWriteSplitsThatWouldFailValidation) {
  auto records = synthetic(20, 5);
  records[3].utterance = "Give me the " + records[3].regions[0].category;
  ASSERT_TRUE(write_imdial_file(input_, records).ok());
  auto rep = split_dataset(options("out"));
  ASSERT_TRUE(rep.ok()) << rep.error().str();
  EXPECT_FALSE(rep->written());
  ASSERT_EQ(rep->findings.size(), 1u);
  EXPECT_EQ(rep->findings[0].rule->id, "names-category");
  EXPECT_FALSE(std::filesystem::exists(tmp_ / "out" / "manifest.json"));
  EXPECT_FALSE(std::filesystem::exists(tmp_ / "out" / "train.imdial.jsonl"));
}

TEST_F(SplitTest, InputErrors) {
  auto o = options("out");
  imdial::testing::spit(tmp_ / "unseen.txt", "flying carpet\n");
  o.unseen_categories_file = tmp_ / "unseen.txt";
  auto rep = split_dataset(o);
  ASSERT_FALSE(rep.ok());
  EXPECT_NE(rep.error().message.find("flying carpet"), std::string::npos);
  auto bad = options("out");
  bad.val = 0.7;
  bad.test_seen = 0.3;
  EXPECT_FALSE(bad.check().ok());
  imdial::testing::spit(input_, "{not json\n");
  auto broken = split_dataset(options("out"));
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.error().line, 1);
}

TEST(SplitRng, UniformBelowIsInRangeAndReproducible) {
  std::mt19937_64 a(42), b(42);
  std::vector<std::uint64_t> counts(3);
  for (int i = 0; i < 3000; ++i) {
    const auto x = uniform_below(a, 3);
    ASSERT_LT(x, 3u);
    ASSERT_EQ(x, uniform_below(b, 3));
    counts[x]++;
  }
  for (auto c : counts) EXPECT_NEAR(static_cast<double>(c), 1000.0, 120.0);
  std::mt19937_64 c(1);
  EXPECT_EQ(uniform_below(c, 1), 0u);
  // mt19937_64 is specified by the standard: its first value for seed 5489 is fixed.
  std::mt19937_64 d(5489);
  EXPECT_EQ(uniform_below(d, 1000), 14514284786278117030ULL % 1000);
}

}  // namespace
}  // namespace imdial::validators
