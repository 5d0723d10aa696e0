// Every rule of the catalogue: a record that trips it and one that passes (RuleCases covers the
// rules that need no files; schema and the image rules are tested through real files below).
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <set>

#include <opencv2/imgcodecs.hpp>

#include "fixtures.h"
#include "imdial/formats/hash.h"
#include "imdial/formats/imdial_io.h"
#include "support/test_support.h"

namespace imdial::validators {
namespace {

using testing::check;
using testing::findings_of;
using testing::good_record;

struct RuleCase {
  std::string rule;
  std::function<void(std::vector<Record>&)> trip;  // from {good_record()}
  std::function<void(std::vector<Record>&)> pass;  // from {good_record()}; nullptr = unchanged
  std::string field;                               // of the first finding
  std::int64_t line = 1;
};

std::vector<RuleCase> rule_cases() {
  return {
      {"duplicate-id", [](auto& v) { v.push_back(good_record("val-0001", Split::kVal)); },
       [](auto& v) { v.push_back(good_record("val-0002", Split::kVal)); }, "id", 2},
      {"index-range", [](auto& v) { v[0].candidates = {0, 5}; }, nullptr, "candidates[1]"},
      {"box-order", [](auto& v) { v[0].regions[1].box = {260, 210, 200, 330}; }, nullptr, "regions[1].box"},
      {"box-outside-image", [](auto& v) { v[0].regions[1].box.x2 = 640.5; },
       [](auto& v) { v[0].regions[1].box.x2 = 640; }, "regions[1].box"},
      {"box-too-small", [](auto& v) { v[0].regions[1].box = {10, 10, 13.9, 40}; },
       [](auto& v) { v[0].regions[1].box = {10, 10, 14, 40}; }, "regions[1].box"},
      {"utterance-empty", [](auto& v) { v[0].utterance = " \t"; }, nullptr, "utterance"},
      {"question-empty", [](auto& v) { v[0].rounds[0].question = ""; }, nullptr, "rounds[0].question"},
      {"answer-empty", [](auto& v) { v[0].rounds[0].answer = "  "; }, nullptr, "rounds[0].answer"},
      {"target-not-final", [](auto& v) { v[0].rounds[0].candidates = {1}; },
       [](auto& v) {  // a test split: no rounds, R_N = R_0
         v[0].split = Split::kTestSeen;
         v[0].rounds.clear();
       },
       "rounds[0].candidates"},
      {"target-unreachable",
       [](auto& v) {
         v[0].candidates = {1};
         v[0].rounds[0] = Round{1, "Is it the bottle?", "No.", {1}};
       },
       [](auto& v) {  // the target index is in no set, but a region on the same object is
         v[0].regions.push_back({Box{61, 181, 140, 330}, "can of coke", std::nullopt});
         v[0].candidates = {1, 2};
         v[0].rounds[0] = Round{2, "Is it the red can?", "Yes.", {2}};
       },
       "target"},
      {"ask-not-candidate",
       [](auto& v) {
         v[0].regions.push_back({Box{400, 100, 500, 300}, "cup", std::nullopt});
         v[0].rounds[0] = Round{2, "Do you want the cup?", "No, the can.", {0}};
       },
       [](auto& v) {  // round 2 asks a region first proposed in R_1
         v[0].regions.push_back({Box{400, 100, 500, 300}, "cup", std::nullopt});
         v[0].candidates = {0};
         v[0].rounds = {Round{0, "The red can?", "Maybe, show me others.", {0, 2}},
                        Round{2, "Do you want the cup?", "No.", {0}}};
       },
       "rounds[0].ask"},
      {"answer-polarity",
       [](auto& v) { v[0].rounds[0] = Round{1, "Do you want the water?", "Yes, that one.", {0}}; },
       [](auto& v) { v[0].rounds[0] = Round{1, "Do you want the water?", "No, the red can.", {0}}; },
       "rounds[0].answer"},
      {"names-category", [](auto& v) { v[0].utterance = "I want a COKE"; }, nullptr, "utterance"},
      {"target-category-missing", [](auto& v) { v[0].regions[0].category = ""; }, nullptr, "regions[0].category"},
      {"duplicate-region", [](auto& v) { v[0].regions[1].box = {61, 181, 140, 331}; },
       [](auto& v) { v[0].regions[1].box = {68, 180, 140, 330}; },  // IoU 0.9
       "candidates"},
      {"split-image-leak", [](auto& v) { v.push_back(good_record("train-0001", Split::kTrain)); },
       [](auto& v) { v.push_back(good_record("train-0001", Split::kTrain, "images/desk.png")); }, "image", 2},
      {"unseen-category-in-train",
       [](auto& v) {
         v[0].split = Split::kTrain;
         Record u = good_record("unseen-0001", Split::kTestUnseen, "images/other.png");
         u.rounds.clear();
         u.regions[0].category = "Can_of_Coke";  // the same category, written differently
         v.push_back(u);
       },
       [](auto& v) {
         v[0].split = Split::kTrain;
         Record u = good_record("unseen-0001", Split::kTestUnseen, "images/other.png");
         u.rounds.clear();
         u.regions[0].category = "stapler";
         u.utterance = "I need to bind these pages";
         v.push_back(u);
       },
       "regions[0].category", 2},
  };
}

TEST(Rules, TheGoodRecordIsClean) {
  auto rep = check({good_record()});
  EXPECT_TRUE(rep.findings.empty()) << testing::all_findings(rep);
  EXPECT_EQ(rep.exit_code(true), ExitCode::kOk);
}

TEST(Rules, EveryRuleTripsAndPasses) {
  for (const RuleCase& c : rule_cases()) {
    SCOPED_TRACE(c.rule);
    std::vector<Record> bad{good_record()};
    c.trip(bad);
    auto rep = check(bad);
    auto hits = findings_of(rep, c.rule);
    ASSERT_FALSE(hits.empty()) << testing::all_findings(rep);
    EXPECT_EQ(hits[0].field, c.field);
    EXPECT_EQ(hits[0].line, c.line);
    EXPECT_EQ(hits[0].file, "mem.imdial.jsonl");
    EXPECT_EQ(hits[0].record, bad[static_cast<std::size_t>(c.line - 1)].id);
    EXPECT_FALSE(hits[0].message.empty());
    // The one-line form names file:line, rule, record and field.
    const std::string line = hits[0].str();
    EXPECT_EQ(line.find('\n'), std::string::npos);
    EXPECT_NE(line.find("mem.imdial.jsonl:" + std::to_string(c.line) + ": "), std::string::npos) << line;
    EXPECT_NE(line.find("[" + c.rule + "]"), std::string::npos) << line;
    EXPECT_NE(line.find(" " + c.field + ": "), std::string::npos) << line;
    EXPECT_NE(line.find("(fix: "), std::string::npos) << line;
    const bool is_error = hits[0].severity() == Severity::kError;
    EXPECT_EQ(rep.exit_code(false) == ExitCode::kFindings, rep.errors > 0);
    EXPECT_EQ(rep.exit_code(true), ExitCode::kFindings);
    if (is_error) {
      EXPECT_EQ(rep.exit_code(false), ExitCode::kFindings);
    }

    std::vector<Record> ok{good_record()};
    if (c.pass) c.pass(ok);
    auto pass = check(ok);
    EXPECT_TRUE(findings_of(pass, c.rule).empty()) << testing::all_findings(pass);
  }
}

// category-not-in-list needs a list (--categories): without one it has nothing to check.
TEST(Rules, CategoryNotInListChecksAgainstTheGivenList) {
  ValidateOptions o;
  auto list = CategoryList::parse("coke can: can of coke\nwater bottle\n", "cats.txt");
  ASSERT_TRUE(list.ok());
  o.categories = std::make_shared<const CategoryList>(std::move(*list));
  EXPECT_TRUE(findings_of(check({good_record()}, o), "category-not-in-list").empty());
  std::vector<Record> bad{good_record()};
  bad[0].regions[1].category = "Teapots";
  auto hits = findings_of(check(bad, o), "category-not-in-list");
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].str(), "mem.imdial.jsonl:1: warning [category-not-in-list] record 'val-0001' regions[1].category: 'Teapots' is "
                           "not in cats.txt (fix: use the list's name, add it (or a synonym) to the list, or map it at ingest "
                           "with --categories)");
  EXPECT_TRUE(findings_of(check(bad), "category-not-in-list").empty());  // no list
  // Asked for by name without a list: a usage error, not "clean".
  ValidateOptions only;
  only.only = {"category-not-in-list"};
  auto refused = validate_records(bad, "mem.imdial.jsonl", only);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().str(), "--only: rule 'category-not-in-list' checks the categories against a list: add --categories FILE");
  only.categories = o.categories;
  ASSERT_TRUE(validate_records(bad, "mem.imdial.jsonl", only).ok());
}

TEST(Rules, EveryRuleHasACase) {
  std::set<std::string> covered;
  for (const auto& c : rule_cases()) covered.insert(c.rule);
  // Tested through files below.
  for (const char* id : {"schema", "image-missing", "image-sha256", "image-size", "split-near-duplicate", "category-not-in-list"})
    covered.insert(id);
  for (const Rule& r : rules()) EXPECT_TRUE(covered.count(std::string(r.id))) << r.id << " has no trip/pass test";
}

TEST(Rules, CatalogueIdsAreUniqueAndComplete) {
  std::set<std::string_view> ids;
  for (const Rule& r : rules()) {
    EXPECT_TRUE(ids.insert(r.id).second) << r.id;
    EXPECT_FALSE(r.summary.empty());
    EXPECT_FALSE(r.hint.empty());
    EXPECT_EQ(find_rule(r.id), &r);
  }
  EXPECT_EQ(find_rule("no-such-rule"), nullptr);
}

TEST(Rules, AllFindingsAreCollectedNotJustTheFirst) {
  Record r = good_record();
  r.candidates = {0, 7};
  r.rounds[0].ask = 8;
  r.rounds[0].candidates = {9};
  r.target = 3;
  r.regions[1].box = {700, 10, 600, 20};  // inverted and outside
  auto rep = check({r});
  auto range = findings_of(rep, "index-range");
  ASSERT_EQ(range.size(), 4u) << testing::all_findings(rep);
  EXPECT_EQ(range[0].field, "candidates[1]");
  EXPECT_EQ(range[1].field, "rounds[0].ask");
  EXPECT_EQ(range[2].field, "rounds[0].candidates[0]");
  EXPECT_EQ(range[3].field, "target");
  EXPECT_EQ(findings_of(rep, "box-order").size(), 1u);
  EXPECT_EQ(findings_of(rep, "box-outside-image").size(), 1u);
  EXPECT_EQ(rep.errors, rep.findings.size() - rep.warnings);
}

TEST(Rules, FindingsAreInFileAndLineOrder) {
  Record a = good_record("a"), b = good_record("b"), c = good_record("a");
  b.utterance = "";
  a.regions[1].box = {10, 10, 11, 11};
  auto rep = check({a, b, c});
  ASSERT_EQ(rep.findings.size(), 3u) << testing::all_findings(rep);
  EXPECT_EQ(rep.findings[0].line, 1);
  EXPECT_EQ(rep.findings[1].line, 2);
  EXPECT_EQ(rep.findings[2].line, 3);
  EXPECT_EQ(rep.findings[2].rule->id, "duplicate-id");
  EXPECT_NE(rep.findings[2].message.find("mem.imdial.jsonl:1"), std::string::npos);
}

TEST(Rules, AnswerPolarityBothWays) {
  Record no_when_target = good_record();
  no_when_target.rounds[0].answer = "Nope, not that";
  auto rep = check({no_when_target});
  auto hits = findings_of(rep, "answer-polarity");
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NE(hits[0].message.find("no-like"), std::string::npos);
  EXPECT_EQ(hits[0].severity(), Severity::kWarning);
  Record no_polarity = good_record();
  no_polarity.rounds[0] = Round{1, "Which one?", "The red can on the left.", {0}};
  EXPECT_TRUE(findings_of(check({no_polarity}), "answer-polarity").empty());
}

TEST(Rules, NamesCategoryConsidersCasePluralAndSynonyms) {
  auto names = [](const std::string& utterance, const std::string& category) {
    Record r = good_record();
    r.utterance = utterance;
    r.regions[0].category = category;
    return !findings_of(check({r}), "names-category").empty();
  };
  EXPECT_TRUE(names("Pass me the Water Bottles please", "water bottle"));
  EXPECT_TRUE(names("I need the scissors", "scissors"));
  EXPECT_TRUE(names("Where are my batteries?", "battery"));
  EXPECT_TRUE(names("Some cola would be great", "can of coke"));  // synonym group
  EXPECT_TRUE(names("I want my mug", "cup"));
  EXPECT_FALSE(names("I want to drink some water", "water bottle"));  // not the whole name
  EXPECT_FALSE(names("I am thirsty", "can of coke"));
  EXPECT_FALSE(names("I need to cut this paper", "scissors"));
  EXPECT_FALSE(names("Something for my coffee cups", "knife"));
}

TEST(Rules, SelectionOnlySkipAndUnknownIds) {
  Record r = good_record();
  r.utterance = "";
  r.regions[1].box = {10, 10, 11, 11};
  ValidateOptions only;
  only.only = {"utterance-empty"};
  auto rep = check({r}, only);
  ASSERT_EQ(rep.findings.size(), 1u);
  EXPECT_EQ(rep.findings[0].rule->id, "utterance-empty");
  EXPECT_EQ(rep.rules_run, 1u);
  ValidateOptions skip;
  skip.skip = {"utterance-empty"};
  EXPECT_TRUE(findings_of(check({r}, skip), "utterance-empty").empty());
  EXPECT_FALSE(findings_of(check({r}, skip), "box-too-small").empty());

  auto bad = select_rules({{"box-ordr"}, {}, false});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().str(), "--only: unknown rule 'box-ordr', did you mean 'box-order'?");
  auto images = select_rules({{"image-sha256"}, {}, false});
  ASSERT_FALSE(images.ok());
  EXPECT_NE(images.error().message.find("--images"), std::string::npos);
  auto without = select_rules({});
  ASSERT_TRUE(without.ok());
  EXPECT_FALSE(without->on(*find_rule("image-missing")));
  EXPECT_TRUE(without->on(*find_rule("schema")));
}

TEST(Rules, StrictMakesWarningsCount) {
  Record r = good_record();
  r.regions[0].category = "";  // a warning only
  auto rep = check({r});
  ASSERT_EQ(rep.warnings, 1u) << testing::all_findings(rep);
  EXPECT_EQ(rep.errors, 0u);
  EXPECT_EQ(rep.exit_code(false), ExitCode::kOk);
  EXPECT_EQ(rep.exit_code(true), ExitCode::kFindings);
}

// --- Rules that need files: schema (through the reader) and the image rules. ---

std::string line_of(const Record& r) { return format_imdial_record(r) + "\n"; }

TEST(RulesOnFiles, SchemaFindingsKeepTheOtherRecords) {
  imdial::testing::TempDir tmp;
  const auto file = tmp / "d.imdial.jsonl";
  Record second = good_record("val-0002");
  second.utterance = "";
  imdial::testing::spit(file, line_of(good_record()) + "{\"imdial\":1,\"id\":\"x\"\n" +
                                  "{\"imdial\":1,\"id\":\"y\",\"split\":\"val\"}\n" + line_of(second));
  ValidateOptions o;
  o.inputs = {file};
  o.data_dir = testing::kDataDir;
  auto rep = validate(o);
  ASSERT_TRUE(rep.ok()) << rep.error().str();
  EXPECT_EQ(rep->records, 2u);
  EXPECT_EQ(rep->unparsed, 2u);
  auto schema = findings_of(*rep, "schema");
  ASSERT_EQ(schema.size(), 2u) << testing::all_findings(*rep);
  EXPECT_EQ(schema[0].line, 2);
  EXPECT_EQ(schema[1].line, 3);
  EXPECT_EQ(schema[1].field, "image");
  EXPECT_EQ(schema[0].file, file.string());
  // The good lines were still checked.
  EXPECT_EQ(findings_of(*rep, "utterance-empty").size(), 1u);
  EXPECT_EQ(findings_of(*rep, "utterance-empty")[0].line, 4);

  // A passing file has no schema findings; an unreadable input is an Error (exit 2).
  imdial::testing::spit(file, line_of(good_record()));
  auto clean = validate(o);
  ASSERT_TRUE(clean.ok());
  EXPECT_TRUE(clean->findings.empty()) << testing::all_findings(*clean);
  o.inputs = {tmp / "missing.jsonl"};
  auto missing = validate(o);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().str(), (tmp / "missing.jsonl").string() + ": no such file");
  o.inputs = {tmp.path()};
  EXPECT_FALSE(validate(o).ok());
}

TEST(RulesOnFiles, MissingWordListsAreAnInputError) {
  imdial::testing::TempDir tmp;
  imdial::testing::spit(tmp / "d.jsonl", line_of(good_record()));
  ValidateOptions o;
  o.inputs = {tmp / "d.jsonl"};
  o.data_dir = tmp.path();  // no words/
  auto rep = validate(o);
  ASSERT_FALSE(rep.ok());
  EXPECT_NE(rep.error().file.find("yes.txt"), std::string::npos);
  o.skip = {"answer-polarity", "names-category"};  // the lists are then not needed
  EXPECT_TRUE(validate(o).ok());
}

class ImageRules : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto examples = std::filesystem::path(IMDIAL_SOURCE_DIR) / "data/examples/images";
    std::filesystem::create_directories(tmp_ / "images");
    std::filesystem::copy_file(examples / "kitchen_0001.png", tmp_ / "images/kitchen.png");
    std::filesystem::copy_file(examples / "desk_0002.png", tmp_ / "images/desk.png");
    // The same picture re-encoded: other bytes, same look.
    cv::Mat img = cv::imread((tmp_ / "images/kitchen.png").string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty());
    ASSERT_TRUE(cv::imwrite((tmp_ / "images/kitchen_copy.jpg").string(), img, {cv::IMWRITE_JPEG_QUALITY, 90}));
    kitchen_sha_ = sha256_file(tmp_ / "images/kitchen.png").value();
  }
  ValidationReport run(const std::vector<Record>& records) {
    const auto file = tmp_ / "d.imdial.jsonl";
    std::string text;
    for (const auto& r : records) text += line_of(r);
    imdial::testing::spit(file, text);
    ValidateOptions o;
    o.inputs = {file};
    o.images = true;
    o.data_dir = testing::kDataDir;
    auto rep = validate(o);
    if (!rep) ADD_FAILURE() << rep.error().str();
    return rep ? *rep : ValidationReport{};
  }
  Record kitchen(std::string id = "val-0001", Split split = Split::kVal) {
    Record r = good_record(std::move(id), split, "images/kitchen.png");
    r.image.sha256 = kitchen_sha_;
    return r;
  }
  imdial::testing::TempDir tmp_;
  std::string kitchen_sha_;
};

TEST_F(ImageRules, RecordedImageMatches) {
  auto rep = run({kitchen()});
  EXPECT_TRUE(rep.findings.empty()) << testing::all_findings(rep);
}

TEST_F(ImageRules, MissingFile) {
  Record r = kitchen();
  r.image.file = "images/nope.png";
  auto hits = findings_of(run({r}), "image-missing");
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].field, "image.file");
  EXPECT_NE(hits[0].message.find("nope.png"), std::string::npos);
}

TEST_F(ImageRules, NotAnImage) {
  imdial::testing::spit(tmp_ / "images/text.png", "not a png");
  Record r = kitchen();
  r.image.file = "images/text.png";
  r.image.sha256.clear();
  EXPECT_EQ(findings_of(run({r}), "image-missing").size(), 1u);
}

TEST_F(ImageRules, Sha256Mismatch) {
  Record r = kitchen();
  r.image.sha256 = std::string(64, 'a');
  auto hits = findings_of(run({r}), "image-sha256");
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NE(hits[0].message.find(kitchen_sha_), std::string::npos);
}

TEST_F(ImageRules, SizeMismatch) {
  Record r = kitchen();
  r.image.width = 1280;
  r.image.height = 960;
  auto hits = findings_of(run({r}), "image-size");
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NE(hits[0].message.find("640x480"), std::string::npos);
}

TEST_F(ImageRules, NearDuplicateAcrossSplits) {
  Record copy = good_record("train-0001", Split::kTrain, "images/kitchen_copy.jpg");
  auto rep = run({kitchen(), copy});
  auto hits = findings_of(rep, "split-near-duplicate");
  ASSERT_EQ(hits.size(), 1u) << testing::all_findings(rep);
  EXPECT_EQ(hits[0].record, "train-0001");
  EXPECT_TRUE(findings_of(rep, "split-image-leak").empty());  // other bytes: not the same image
  // A different picture in the other split, or the look-alike in the same split, passes.
  Record other = good_record("train-0001", Split::kTrain, "images/desk.png");
  EXPECT_TRUE(findings_of(run({kitchen(), other}), "split-near-duplicate").empty());
  Record same_split = good_record("val-0002", Split::kVal, "images/kitchen_copy.jpg");
  EXPECT_TRUE(findings_of(run({kitchen(), same_split}), "split-near-duplicate").empty());
}

TEST_F(ImageRules, LeakFoundByRealHashWhenNoneIsRecorded) {
  std::filesystem::copy_file(tmp_ / "images/kitchen.png", tmp_ / "images/kitchen_again.png");
  Record a = good_record("val-0001", Split::kVal, "images/kitchen.png");
  Record b = good_record("train-0001", Split::kTrain, "images/kitchen_again.png");
  auto rep = run({a, b});
  EXPECT_EQ(findings_of(rep, "split-image-leak").size(), 1u) << testing::all_findings(rep);
}

}  // namespace
}  // namespace imdial::validators
