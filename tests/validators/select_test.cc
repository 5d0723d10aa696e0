// --where / --ids (validators/select.h), imdial merge and imdial filter (dataset_ops.h), and the
// selection in stats, validate and eval, end to end.
#include "imdial/validators/select.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <set>

#include "fixtures.h"
#include "imdial/formats/imdial_io.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/quantize.h"
#include "imdial/validators/dataset_ops.h"
#include "imdial/validators/diff.h"
#include "support/test_support.h"

namespace imdial::validators {
namespace {

namespace fs = std::filesystem;
using imdial::testing::run_imdial;
using testing::good_record;

bool where(const std::string& expr, const Record& r, std::vector<std::string> findings = {}) {
  auto f = RecordFilter::parse(expr);
  EXPECT_TRUE(f.ok()) << expr << ": " << (f.ok() ? "" : f.error().str());
  return f.ok() && f->matches(r, findings);
}

std::string error_of(const std::string& expr) {
  auto f = RecordFilter::parse(expr);
  return f.ok() ? "parsed" : f.error().str();
}

TEST(Where, EveryFieldAndOperator) {
  Record r = good_record("ls-42");
  r.cloud = CloudRef{"c.pcd", CloudFormat::kPcd, std::nullopt, std::nullopt};
  EXPECT_TRUE(where("split == val", r));
  EXPECT_FALSE(where("split == train", r));
  EXPECT_TRUE(where("split != train", r));
  EXPECT_TRUE(where("id == 'ls-4*'", r));
  EXPECT_FALSE(where("id == ls-5?", r));
  EXPECT_TRUE(where("image contains KITCHEN", r));
  EXPECT_TRUE(where("category == \"Can_of  Coke\"", r));  // compared as the rules do
  EXPECT_TRUE(where("category == 'water bottle'", r));
  EXPECT_FALSE(where("target.category == 'water bottle'", r));
  EXPECT_TRUE(where("target.category == 'can of coke'", r));
  EXPECT_TRUE(where("category != mug", r));
  EXPECT_TRUE(where("category == 'Can_of*'", r));  // globs survive the normalisation
  EXPECT_TRUE(where("category == '* bottle'", r));
  EXPECT_FALSE(where("category == 'bottle*'", r));
  EXPECT_TRUE(where("regions == 2 and candidates >= 2 and rounds < 2 and rounds > 0 and rounds <= 1", r));
  EXPECT_TRUE(where("utterance contains THIRST", r));
  EXPECT_TRUE(where("utterance matches '^i am t.*y$'", r));
  EXPECT_TRUE(where("question contains red and answer == 'Yes, that one.'", r));
  EXPECT_TRUE(where("has_cloud", r));
  EXPECT_FALSE(where("not has_cloud", r));
  EXPECT_TRUE(where("finding == names-category", r, {"names-category"}));
  EXPECT_FALSE(where("finding == names-category", r, {"box-order"}));
  // and binds tighter than or; parentheses; not.
  EXPECT_TRUE(where("split == train and rounds == 5 or has_cloud", r));
  EXPECT_FALSE(where("split == train and (rounds == 5 or has_cloud)", r));
  EXPECT_TRUE(where("not (split == train or regions > 2)", r));
  EXPECT_TRUE(RecordFilter::parse("finding == box-order")->needs_findings());
  EXPECT_FALSE(RecordFilter::parse("split == val")->needs_findings());
}

// contains and matches run in RE2: linear in the text, no recursion, so a long text or a
// backtracking pattern neither crashes nor hangs; UTF-8 and Unicode case folding.
TEST(Where, PatternsAreSafeOnLongTextsAndKnowUnicode) {
  Record r = good_record("ls-42");
  r.utterance = std::string(30000, 'x') + " coke";
  EXPECT_TRUE(where("utterance matches '.*coke'", r));
  EXPECT_TRUE(where("utterance matches 'x+ coke'", r));
  EXPECT_FALSE(where("utterance matches '(.*)*y$'", r));
  r.utterance = "Un café ☕, please";
  EXPECT_TRUE(where("utterance contains 'CAFÉ'", r));
  r.id = "café-1";
  EXPECT_TRUE(where("id == café*", r));  // UTF-8 in an unquoted word
  EXPECT_TRUE(where("utterance matches 'un caf. .,'", r));  // a dot is a character, not a byte
  EXPECT_TRUE(where("utterance contains '(.*'", r) == false);  // contains is literal
  r.utterance = "a (.* b";
  EXPECT_TRUE(where("utterance contains '(.*'", r));
  // Deeply nested groups are compiled without recursion; a pattern past RE2's memory budget is
  // an error at its place.
  const std::string deep = std::string(30000, '(') + "a" + std::string(30000, ')');
  EXPECT_TRUE(where("utterance matches '" + deep + "'", r));
  EXPECT_EQ(error_of("utterance matches '(((a{100}){100}){100})'").rfind("--where: 1:19: not a regular expression: ", 0), 0u)
      << error_of("utterance matches '(((a{100}){100}){100})'");
}

TEST(Where, ErrorsNameThePositionAndTheFix) {
  EXPECT_EQ(error_of("split == val and catgory == mug"), "--where: 1:18: unknown field 'catgory', did you mean 'category'?");
  EXPECT_EQ(error_of("split == training"), "--where: 1:10: unknown split 'training' (expected train, val, test-seen, test-unseen, test-cluttered or unassigned)");
  EXPECT_EQ(error_of("regions contains 2"), "--where: 1:9: 'regions' takes ==, !=, <, <=, >, >=, not 'contains'");
  EXPECT_EQ(error_of("rounds >= two"), "--where: 1:11: 'rounds' is a count: 'two' is not a whole number");
  EXPECT_EQ(error_of("finding == names-categry"), "--where: 1:12: unknown rule 'names-categry', did you mean 'names-category'?");
  EXPECT_EQ(error_of("split = val"), "--where: 1:7: '=' is not an operator (==, !=, <, <=, >, >=)");
  EXPECT_EQ(error_of("(split == val"), "--where: 1:14: expected ')' before 'the end'");
  EXPECT_EQ(error_of("split == val rounds == 1"), "--where: 1:14: unexpected 'rounds' (expected and, or or the end)");
  EXPECT_EQ(error_of("utterance contains \"milk"), "--where: 1:20: a string without its closing \"");
  EXPECT_EQ(error_of("utterance matches '(('"), error_of("utterance matches '(('"));
  EXPECT_EQ(error_of("utterance matches '(('").rfind("--where: 1:19: not a regular expression: ", 0), 0u);
  EXPECT_EQ(error_of(""), "--where: 1:1: an empty expression (e.g. split == val and category == \"coke can\")");
  EXPECT_EQ(error_of(std::string(300, '(') + "has_cloud" + std::string(300, ')')), "--where: 1:201: nested deeper than 200 levels");
  std::string chain = "has_cloud";
  for (int i = 0; i < 1000; ++i) chain += " or has_cloud";
  EXPECT_EQ(error_of(chain).rfind("--where: 1:", 0), 0u);
  EXPECT_NE(error_of(chain).find("more than 1000 tests in one expression"), std::string::npos);
  EXPECT_EQ(error_of("split ==\n  val and x == 1"), "--where: 2:11: unknown field 'x' (fields: split, id, image, category, "
                                                   "target.category, regions, candidates, rounds, utterance, question, answer, "
                                                   "finding, has_cloud)");
}

class DatasetOps : public ::testing::Test {
 protected:
  fs::path write(const std::string& name, const std::vector<Record>& records) {
    const fs::path p = tmp_ / name;
    fs::create_directories(p.parent_path());
    EXPECT_TRUE(write_imdial_file(p, records).ok());
    return p;
  }
  static std::vector<Record> mixed() {
    std::vector<Record> v;
    for (int i = 0; i < 6; ++i) {
      Record r = good_record("r" + std::to_string(i), i % 3 == 0 ? Split::kTrain : i % 3 == 1 ? Split::kVal : Split::kTestSeen,
                             "images/" + std::to_string(i) + ".png");
      if (i == 4) r.regions[1].category = "mug";
      v.push_back(r);
    }
    return v;
  }
  imdial::testing::TempDir tmp_;
};

TEST_F(DatasetOps, FilterIntoSplitsAndMergeBackGivesTheFile) {
  std::vector<Record> records = mixed();
  std::stable_sort(records.begin(), records.end(), [](const Record& a, const Record& b) { return a.split < b.split; });
  const fs::path all = write("all.imdial.jsonl", records);
  std::vector<std::string> merge = {"merge"};
  for (std::string split : {"train", "val", "test-seen"}) {
    const fs::path part = tmp_ / "parts" / (split + ".imdial.jsonl");
    fs::create_directories(part.parent_path());
    auto r = run_imdial({"filter", all.string(), "-o", part.string(), "--where", "split == " + split});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "wrote 2 of 6 records to " + part.string() + "\n");
    // Paths rewritten for the parts' folder.
    EXPECT_EQ(read_imdial_file(part).records.at(0).image.file.rfind("../images/", 0), 0u);
    merge.push_back(part.string());
  }
  merge.insert(merge.end(), {"-o", (tmp_ / "merged.imdial.jsonl").string()});
  auto m = run_imdial(merge);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(imdial::testing::slurp(tmp_ / "merged.imdial.jsonl"), imdial::testing::slurp(all));
}

// The real sample: ingested, split (its splits interleave in the export's task order), merged back
// with --order id into the sample with its splits; filtered into its splits again, each part is the
// split's own file byte for byte, and the parts merge back into that file byte for byte.
TEST_F(DatasetOps, TheSampleFilteredIntoItsSplitsMergesBackInOrder) {
  const fs::path sample = fs::path(IMDIAL_SOURCE_DIR) / "data" / "sample";
  const fs::path ingested = tmp_ / "sample.imdial.jsonl";
  auto in = run_imdial({"ingest", "labelstudio", (sample / "labelstudio-export.json").string(), "--images",
                        (sample / "images").string(), "--clouds", (sample / "scenes").string(), "-o", ingested.string()});
  ASSERT_EQ(in.exit_code, 0) << in.err;
  const fs::path splits = tmp_ / "splits";
  auto sp = run_imdial({"split", ingested.string(), "-o", splits.string(), "--seed", "7", "--val", "0.2"});
  ASSERT_EQ(sp.exit_code, 0) << sp.err;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(splits))
    if (e.path().extension() == ".jsonl") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  ASSERT_GE(names.size(), 2u);
  const fs::path all = splits / "all.imdial.jsonl";
  std::vector<std::string> merge = {"merge", "--order", "id", "-o", all.string()};
  for (const auto& n : names) merge.push_back((splits / n).string());
  auto m = run_imdial(merge);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  // The ingest's records in the ingest's order, each with its split.
  LoadedDataset before = read_imdial_file(ingested), after = read_imdial_file(all);
  ASSERT_EQ(after.records.size(), before.records.size());
  std::set<Split> seen;
  bool interleaved = false;
  for (std::size_t i = 0; i < before.records.size(); ++i) {
    Record r = after.records[i];
    seen.insert(r.split);
    if (i > 0 && r.split != after.records[i - 1].split && seen.count(r.split)) interleaved = true;
    r.split = before.records[i].split;
    rebase_record_paths(r, all, ingested);
    EXPECT_EQ(r, before.records[i]) << i;
  }
  EXPECT_TRUE(interleaved) << "the sample's splits should interleave, or this tests nothing";
  // Filtered into its splits beside the split files: the same bytes.
  std::vector<std::string> back = {"merge", "--order", "id", "-o", (splits / "back.imdial.jsonl").string()};
  for (const auto& n : names) {
    const std::string split = n.substr(0, n.find('.'));
    const fs::path part = splits / ("again-" + n);
    auto f = run_imdial({"filter", all.string(), "-o", part.string(), "--where", "split == " + split});
    ASSERT_EQ(f.exit_code, 0) << f.err;
    EXPECT_EQ(imdial::testing::slurp(part), imdial::testing::slurp(splits / n)) << n;
    back.push_back(part.string());
  }
  auto b = run_imdial(back);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(imdial::testing::slurp(splits / "back.imdial.jsonl"), imdial::testing::slurp(all));
  // In the inputs' order (the default) the merge is the parts one after the other.
  auto cat = run_imdial({"merge", (splits / names[0]).string(), (splits / names[1]).string(), "-o", (splits / "cat.imdial.jsonl").string()});
  ASSERT_EQ(cat.exit_code, 0) << cat.err;
  EXPECT_EQ(imdial::testing::slurp(splits / "cat.imdial.jsonl"),
            imdial::testing::slurp(splits / names[0]) + imdial::testing::slurp(splits / names[1]));
  auto bad = run_imdial({"merge", "--order", "task", (splits / names[0]).string(), "-o", (tmp_ / "x.jsonl").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err, "imdial: --order: unknown order 'task' (inputs or id)\n");
  EXPECT_FALSE(fs::exists(tmp_ / "x.jsonl"));
}

// On the real sample every image holds several targets: held-out categories drawn by fraction
// share their images with seen ones, so test-unseen stays empty, and the split says so. A
// --unseen-categories file saved with a byte-order mark and CRLF reads as its names.
TEST_F(DatasetOps, SplitSaysWhereHeldOutTargetsWent) {
  const fs::path sample = fs::path(IMDIAL_SOURCE_DIR) / "data" / "sample";
  const fs::path d = tmp_ / "sample.imdial.jsonl";
  ASSERT_EQ(run_imdial({"ingest", "labelstudio", (sample / "labelstudio-export.json").string(), "--images", (sample / "images").string(),
                        "-o", d.string()}).exit_code, 0);
  auto r = run_imdial({"split", d.string(), "-o", (tmp_ / "uf").string(), "--unseen-fraction", "0.3", "--seed", "7"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("note: 12 dialogues of 12 with a held-out target share an image with seen targets: kept out of train, "
                       "in val/test-seen, not test-unseen (test-unseen is empty)"),
            std::string::npos) << r.out;
  imdial::testing::spit(tmp_ / "unseen.txt", "\xEF\xBB\xBF" "tea box\r\n");
  auto b = run_imdial({"split", d.string(), "-o", (tmp_ / "ub").string(), "--unseen-categories", (tmp_ / "unseen.txt").string()});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.out.find("held out: 'tea box'"), std::string::npos) << b.out;
  EXPECT_TRUE(fs::exists(tmp_ / "ub" / "test-unseen.imdial.jsonl"));
}

TEST_F(DatasetOps, MergeResolvesDuplicatesOnlyWhenTold) {
  const fs::path a = write("a.imdial.jsonl", {good_record("x"), good_record("y", Split::kVal, "images/2.png")});
  const fs::path b = write("b.imdial.jsonl", {good_record("x", Split::kVal, "images/3.png")});
  const fs::path out = tmp_ / "m.imdial.jsonl";
  auto r = run_imdial({"merge", a.string(), b.string(), "-o", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "imdial: " + b.string() + ":1: id: record 'x' is also " + a.string() +
                       ":1 (--on-duplicate keep-first, keep-last or rename)\n");
  EXPECT_FALSE(fs::exists(out));
  auto first = [&](const std::string& policy) {
    EXPECT_EQ(run_imdial({"merge", a.string(), b.string(), "-o", out.string(), "--on-duplicate", policy}).exit_code, 0);
    return read_imdial_file(out).records;
  };
  auto kf = first("keep-first");
  ASSERT_EQ(kf.size(), 2u);
  EXPECT_EQ(kf[0].image.file, "images/kitchen.png");
  auto kl = first("keep-last");
  ASSERT_EQ(kl.size(), 2u);
  EXPECT_EQ(kl[0].id, "y");
  EXPECT_EQ(kl[1].image.file, "images/3.png");
  auto rn = first("rename");
  ASSERT_EQ(rn.size(), 3u);
  EXPECT_EQ(rn[2].id, "x-2");
  EXPECT_EQ(run_imdial({"merge", a.string(), "-o", out.string(), "--on-duplicate", "newest"}).err,
            "imdial: --on-duplicate: unknown policy 'newest' (error, keep-first, keep-last or rename)\n");
}

TEST_F(DatasetOps, MergeReportsBoxConflictsQuantisationAndInvalidOutput) {
  Record a = good_record("a"), b = good_record("b");
  a.image.sha256 = b.image.sha256 = std::string(64, 'c');
  b.regions[0].box = Box{62, 180, 140, 336};
  const fs::path fa = write("a.imdial.jsonl", {a}), fb = write("b.imdial.jsonl", {b});
  const fs::path out = tmp_ / "m.imdial.jsonl";
  auto r = run_imdial({"merge", fa.string(), fb.string(), "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "imdial: warning: image sha256:cccccccccccc…: 'can of coke' is box 60,180,140,330 at " + fa.string() +
                       ":1 regions[0] and 62,180,140,336 at " + fb.string() + ":1 regions[0] (corners up to 6 px apart)\n");
  EXPECT_NE(r.out.find("1 box conflict"), std::string::npos);
  // Quantised differently.
  Record qa = good_record("qa"), qb = good_record("qb", Split::kVal, "images/2.png");
  add_quantized_view(qa, Quantizer{1000, QuantMode::kRound});
  add_quantized_view(qb, Quantizer{500, QuantMode::kRound});
  const fs::path q1 = write("q1.imdial.jsonl", {qa}), q2 = write("q2.imdial.jsonl", {qb});
  auto q = run_imdial({"merge", q1.string(), q2.string(), "-o", out.string()});
  EXPECT_EQ(q.exit_code, 2);
  EXPECT_EQ(q.err, "imdial: " + q2.string() + ":1: quant: quantised with 500 bins (round), " + q1.string() +
                       ":1 with 1000 (round): give --requantize to use the first file's settings\n");
  auto rq = run_imdial({"merge", q1.string(), q2.string(), "-o", out.string(), "--requantize"});
  ASSERT_EQ(rq.exit_code, 0) << rq.err;
  // Records without an image hash cannot be matched by image: said, not skipped silently.
  EXPECT_EQ(rq.err, "imdial: note: 2 records without an image sha256 (ingested with --no-images?): not checked for box conflicts\n");
  EXPECT_EQ(read_imdial_file(out).records[1].quant->bins, 1000);
  // An output that does not validate is not written.
  fs::remove(out);
  Record bad = good_record("bad", Split::kVal, "images/9.png");
  bad.utterance = "Give me the can of coke";
  auto v = run_imdial({"merge", write("bad.imdial.jsonl", {bad}).string(), "-o", out.string()});
  EXPECT_EQ(v.exit_code, 1);
  EXPECT_NE(v.err.find("[names-category]"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("nothing written"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run_imdial({"merge", fa.string(), "-o", fa.string()}).err,
            "imdial: -o: the output is also an input (" + fa.string() + "): write the output elsewhere\n");
}

TEST_F(DatasetOps, FilterIdsAndItsErrors) {
  const fs::path all = write("all.imdial.jsonl", mixed());
  imdial::testing::spit(tmp_ / "ids.txt", "# reviewed\nr1\n  r4  \n\n");
  const fs::path out = tmp_ / "f.imdial.jsonl";
  auto r = run_imdial({"filter", all.string(), "-o", out.string(), "--ids", (tmp_ / "ids.txt").string(), "--where", "category == mug"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_imdial_file(out).records.size(), 1u);
  // A byte-order mark and CRLF line ends are not part of the ids.
  imdial::testing::spit(tmp_ / "bom-ids.txt", "\xEF\xBB\xBF" "r1\r\nr4\r\n");
  auto bom = run_imdial({"filter", all.string(), "-o", out.string(), "--ids", (tmp_ / "bom-ids.txt").string()});
  ASSERT_EQ(bom.exit_code, 0) << bom.err;
  EXPECT_EQ(read_imdial_file(out).records.size(), 2u);
  fs::remove(out);
  // The first missing id by line (not by name), with its line.
  imdial::testing::spit(tmp_ / "bad-ids.txt", "r1\n# next\nzz\nnope\n");
  EXPECT_EQ(run_imdial({"filter", all.string(), "-o", out.string(), "--ids", (tmp_ / "bad-ids.txt").string()}).err,
            "imdial: " + (tmp_ / "bad-ids.txt").string() + ":3: id 'zz' is no record of " + all.string() + " (and 1 more)\n");
  imdial::testing::spit(tmp_ / "empty.txt", "# none\n");
  EXPECT_EQ(run_imdial({"filter", all.string(), "-o", out.string(), "--ids", (tmp_ / "empty.txt").string()}).err,
            "imdial: " + (tmp_ / "empty.txt").string() + ": no ids\n");
  fs::remove(out);
  auto none = run_imdial({"filter", all.string(), "-o", out.string(), "--where", "rounds > 5"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(none.err, "imdial: " + all.string() + ": the selection keeps none of its 6 records: nothing written\n");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run_imdial({"filter", all.string(), "-o", out.string()}).err,
            "imdial: --where: nothing to select by: give --where EXPR and/or --ids FILE\n");
  EXPECT_EQ(run_imdial({"filter", all.string(), "-o", out.string(), "--where", "catgory == mug"}).err,
            "imdial: --where: 1:1: unknown field 'catgory', did you mean 'category'?\n");
}

TEST_F(DatasetOps, StatsAndValidateTakeTheSelection) {
  std::vector<Record> records = mixed();
  records[0].utterance = "Give me the can of coke";  // names-category on r0 (train)
  const fs::path all = write("all.imdial.jsonl", records);
  auto s = run_imdial({"stats", all.string(), "--where", "split == val", "--format", "json"});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_NE(s.out.find("\"dialogues\":2"), std::string::npos) << s.out;
  auto v = run_imdial({"validate", all.string(), "--where", "split == val"});
  EXPECT_EQ(v.exit_code, 0) << v.out;
  EXPECT_NE(v.out.find("2 records in 1 file"), std::string::npos) << v.out;
  auto v2 = run_imdial({"validate", all.string(), "--where", "finding == names-category"});
  EXPECT_EQ(v2.exit_code, 1);
  EXPECT_NE(v2.out.find("1 record in 1 file"), std::string::npos) << v2.out;
  // A finding that only this run's options produce (--min-box) is what --where sees.
  auto v3 = run_imdial({"validate", all.string(), "--min-box", "100", "--where", "finding == box-too-small"});
  EXPECT_NE(v3.out.find("6 records in 1 file"), std::string::npos) << v3.out;
  auto none = run_imdial({"validate", all.string(), "--where", "rounds > 5"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(none.err, "imdial: " + all.string() + ": the selection (--where / --ids) keeps none of its 6 records\n");
  auto empty = run_imdial({"stats", all.string(), "--where", ""});
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_EQ(empty.err, "imdial: --where: 1:1: an empty expression (e.g. split == val and category == \"coke can\")\n");
}

// Several files are one dataset: an id in two of them, or one file given twice, would count its
// records twice in every figure.
TEST_F(DatasetOps, StatsRefusesARecordInTwoFiles) {
  const fs::path a = write("a.imdial.jsonl", mixed());
  std::vector<Record> other = {good_record("z", Split::kVal, "images/8.png"), good_record("r2", Split::kVal, "images/9.png")};
  const fs::path b = write("b.imdial.jsonl", other);
  auto r = run_imdial({"stats", a.string(), b.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "imdial: " + b.string() + ":2: id: record 'r2' is also " + a.string() + ":3\n");
  auto twice = run_imdial({"stats", a.string(), a.string()});
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_EQ(twice.err, "imdial: " + a.string() + ": is given twice\n");
  other[1].id = "y";
  write("b.imdial.jsonl", other);
  auto ok = run_imdial({"stats", a.string(), b.string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ok.out.rfind("records 8,", 0), 0u) << ok.out;
}

TEST_F(DatasetOps, EvalScoresTheSelectionAndIgnoresTheOthersPredictions) {
  const fs::path all = write("all.imdial.jsonl", mixed());
  std::string preds;
  for (int i = 0; i < 6; ++i)
    preds += "{\"id\":\"r" + std::to_string(i) + "\",\"method\":\"m\",\"box\":" + (i == 1 ? "[0,0,1,1]" : "[60,180,140,330]") + "}\n";
  imdial::testing::spit(tmp_ / "p.jsonl", preds);
  auto r = run_imdial({"eval", (tmp_ / "p.jsonl").string(), "--dataset", all.string(), "--where", "split == val", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"records\":2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--where/--ids: 2 records selected; 4 predictions of records outside the selection ignored"), std::string::npos);
  EXPECT_NE(r.out.find("\"k\":1,\"n\":2"), std::string::npos) << r.out;
  // An id in no record stays an error.
  imdial::testing::spit(tmp_ / "q.jsonl", preds + "{\"id\":\"zz\",\"method\":\"m\",\"box\":[1,1,2,2]}\n");
  auto q = run_imdial({"eval", (tmp_ / "q.jsonl").string(), "--dataset", all.string(), "--where", "split == val"});
  EXPECT_EQ(q.exit_code, 2);
  EXPECT_EQ(q.err, "imdial: " + (tmp_ / "q.jsonl").string() + ":7: id: 'zz' is not a record of the dataset\n");
}

TEST_F(DatasetOps, DiffSaysWhatChangedRecordByRecord) {
  std::vector<Record> before = mixed();
  std::vector<Record> after = before;
  after[1].regions[0].box = Box{62, 180, 140, 336};
  after[1].utterance = "I'm thirsty";
  after[2].target = 1;
  after[3].rounds[0].answer = "Yes.";
  before[5].cloud = CloudRef{"c.pcd", CloudFormat::kPcd, std::nullopt, std::nullopt};
  after[5].cloud = CloudRef{"c.pcd", CloudFormat::kPcd, std::nullopt, 0.001};
  after.erase(after.begin() + 4);
  after.push_back(good_record("new", Split::kVal, "images/9.png"));
  const fs::path a = write("a.imdial.jsonl", before), b = write("b.imdial.jsonl", after);
  auto r = run_imdial({"diff", a.string(), b.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "- r4 (removed)\n"
                   "+ new (added)\n"
                   "~ r1: regions[0].box: moved by up to 6 px (60,180,140,330 -> 62,180,140,336)\n"
                   "~ r1: utterance: \"I am thirsty\" -> \"I'm thirsty\"\n"
                   "~ r2: target: 0 -> 1\n"
                   "~ r3: rounds[0].answer: \"Yes, that one.\" -> \"Yes.\"\n"
                   "~ r5: cloud.format: {\"format\":\"pcd\"} -> {\"format\":\"pcd\",\"depth_scale\":0.001}\n"
                   "6 records in " + a.string() + ", 6 in " + b.string() + ": 1 added, 1 removed, 4 changed (5 fields), 1 unchanged\n");
  auto j = run_imdial({"diff", a.string(), b.string(), "--format", "json"});
  EXPECT_NE(j.out.find("{\"field\":\"regions[0].box\",\"kind\":\"box\",\"before\":\"60,180,140,330\",\"after\":\"62,180,140,336\",\"moved_px\":6}"),
            std::string::npos) << j.out;
  EXPECT_NE(j.out.find("\"summary\":{\"added\":1,\"removed\":1,\"changed\":4,\"fields\":5,\"unchanged\":1}"), std::string::npos);
  auto same = run_imdial({"diff", a.string(), a.string()});
  EXPECT_EQ(same.exit_code, 0);
  // Paths compare by the file they reach: a merge into another folder rewrites every path and is
  // the same dataset; a copy with the same strings in another folder names other files.
  const fs::path elsewhere = tmp_ / "x" / "y" / "a.imdial.jsonl";
  fs::create_directories(elsewhere.parent_path());
  ASSERT_EQ(run_imdial({"merge", a.string(), "-o", elsewhere.string()}).exit_code, 0);
  ASSERT_NE(imdial::testing::slurp(elsewhere), imdial::testing::slurp(a));
  auto moved = run_imdial({"diff", a.string(), elsewhere.string()});
  EXPECT_EQ(moved.exit_code, 0) << moved.out;
  fs::copy_file(a, tmp_ / "x" / "copy.imdial.jsonl");
  auto copied = run_imdial({"diff", a.string(), (tmp_ / "x" / "copy.imdial.jsonl").string()});
  EXPECT_EQ(copied.exit_code, 1);
  EXPECT_NE(copied.out.find("~ r0: image.file: \"images/0.png\" -> \"images/0.png (from " + (tmp_ / "x").string() + ": another file)\""),
            std::string::npos) << copied.out;
  EXPECT_EQ(run_imdial({"diff", a.string(), (tmp_ / "nope.jsonl").string()}).exit_code, 2);
}

// Every part of a record counts, each under its own name: a region's quantised view and the
// provenance too (no change is hidden behind another field or left out).
TEST(Diff, BinsAndSourceAreFieldsOfTheirOwn) {
  Record a = good_record("r");
  a.regions[0].bins = std::array<int, 4>{94, 375, 219, 688};
  a.source = {{"labelstudio_task", std::int64_t{40}}};
  Record b = a;
  EXPECT_TRUE(diff_records(a, b).empty());
  b.regions[0].bins = std::array<int, 4>{94, 375, 219, 689};
  b.source = {{"labelstudio_task", std::int64_t{41}}};
  auto changes = diff_records(a, b);
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0].field, "regions[0].bins");
  EXPECT_EQ(changes[0].before, "[94,375,219,688]");
  EXPECT_EQ(changes[0].after, "[94,375,219,689]");
  EXPECT_EQ(changes[1].field, "source");
  EXPECT_EQ(changes[1].before, "{\"labelstudio_task\":40}");
  EXPECT_EQ(changes[1].after, "{\"labelstudio_task\":41}");
  b = a;
  b.regions[1].bins.reset();
  ASSERT_EQ(diff_records(a, b).size(), 0u);  // regions[1] had none either
  b.regions[0].bins.reset();
  ASSERT_EQ(diff_records(a, b).size(), 1u);
  EXPECT_EQ(diff_records(a, b)[0].after, "none");
}

}  // namespace
}  // namespace imdial::validators
