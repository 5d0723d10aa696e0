// --by ambiguity (|R_0| >= 2 or not) and the --grasps join (grasp success = hit at 0.5 and the
// replay line's failure "none"), on hand-built records and predictions (eval/README.md, "Table 4").
#include <gtest/gtest.h>

#include "fixtures.h"
#include "imdial/eval/evaluate.h"

namespace imdial::eval {
namespace {

using testing::make_prediction;
using testing::make_record;
using testing::TempDir;
using testing::write_text;

const Box kTarget{10, 10, 110, 110};
const Box kOther{300, 300, 400, 400};

// a1, a2: two candidates (ambiguous); n1, n2, n3: one candidate (non-ambiguous).
std::vector<Record> records() {
  return {make_record("a1", Split::kTestSeen, kTarget, "cup", {kOther}),
          make_record("a2", Split::kTestSeen, kTarget, "cup", {kOther}),
          make_record("n1", Split::kTestSeen, kTarget), make_record("n2", Split::kTestSeen, kTarget),
          make_record("n3", Split::kTestSeen, kTarget)};
}

// a1 hit, a2 miss, n1 hit, n2 hit, n3 no prediction; all from the file "preds.jsonl".
std::vector<Prediction> predictions() {
  std::vector<Prediction> out = {make_prediction("a1", kTarget), make_prediction("a2", kOther),
                                 make_prediction("n1", kTarget), make_prediction("n2", kTarget)};
  for (Prediction& p : out) p.file = "preds.jsonl";
  return out;
}

EvalOptions options(std::vector<std::string> by) {
  EvalOptions o;
  o.predictions = {"preds.jsonl"};
  o.by = std::move(by);
  return o;
}

TEST(Ambiguity, GroupsByTheInitialCandidateCount) {
  EvalResult r = evaluate(records(), predictions(), options({"ambiguity"}));
  ASSERT_TRUE(r.report) << (r.errors.empty() ? "" : r.errors[0].str());
  const GroupRow* amb = r.report->find("m", "all", "all", kAmbiguous);
  const GroupRow* non = r.report->find("m", "all", "all", kNonAmbiguous);
  ASSERT_NE(amb, nullptr);
  ASSERT_NE(non, nullptr);
  EXPECT_EQ(amb->dimension, "ambiguity");
  EXPECT_EQ(amb->n, 2);
  EXPECT_EQ(amb->acc[0].k, 1);  // a1
  EXPECT_EQ(non->n, 3);
  EXPECT_EQ(non->missing, 1);   // n3
  EXPECT_EQ(non->acc[0].k, 2);  // n1, n2
  EXPECT_EQ(r.report->find("m")->n, 5);
  EXPECT_FALSE(r.report->find("m")->grasp);  // no --grasps
}

TEST(Ambiguity, NotAskedForNoGroups) {
  EvalResult r = evaluate(records(), predictions(), options({}));
  ASSERT_TRUE(r.report);
  EXPECT_EQ(r.report->find("m", "all", "all", kAmbiguous), nullptr);
}

TEST(Grasps, SuccessNeedsAHitAndFailureNone) {
  TempDir dir;
  // a1 hit + none: success. a2 miss + none: graspable, no success. n1 hit + too_wide: no success.
  // n2 hit, no line: failure, counted. n3 no prediction: failure, not "no line".
  write_text(dir / "grasps.jsonl",
             "{\"id\":\"a1\",\"failure\":\"none\",\"box\":[10,10,110,110]}\n"
             "{\"id\":\"a2\",\"failure\":\"none\"}\n"
             "\n"
             "{\"id\":\"n1\",\"failure\":\"too_wide\"}\n");
  EvalOptions o = options({"ambiguity"});
  o.grasps = {dir / "grasps.jsonl"};
  EvalResult r = evaluate(records(), predictions(), o);
  ASSERT_TRUE(r.report) << (r.errors.empty() ? "" : r.errors[0].str());
  const GroupRow* all = r.report->find("m");
  ASSERT_TRUE(all->grasp);
  EXPECT_EQ(all->grasp->success.k, 1);
  EXPECT_EQ(all->grasp->success.n, 5);
  EXPECT_EQ(all->grasp->graspable, 2);
  EXPECT_EQ(all->grasp->no_line, 1);
  const GroupRow* amb = r.report->find("m", "all", "all", kAmbiguous);
  EXPECT_EQ(amb->grasp->success.k, 1);
  EXPECT_EQ(amb->grasp->success.n, 2);
  const GroupRow* non = r.report->find("m", "all", "all", kNonAmbiguous);
  EXPECT_EQ(non->grasp->success.k, 0);
  EXPECT_EQ(non->grasp->no_line, 1);
}

TEST(Grasps, BadLinesNameFileLineAndField) {
  TempDir dir;
  struct Case {
    std::string text, expected;
  } cases[] = {
      {"{\"id\":\"a1\",\"failure\":\"none\"}\n{\"id\":\"zz\",\"failure\":\"none\"}\n",
       ":2: id: 'zz' is not a record of the dataset"},
      {"{\"id\":\"a1\"}\n", ":1: failure:"},
      {"{\"id\":\"a1\",\"failure\":\"dropped\"}\n", ":1: failure: unknown failure reason 'dropped'"},
      {"{\"id\":\"a1\",\"failure\":\"none\"}\n{\"id\":\"a1\",\"failure\":\"none\"}\n",
       ":2: id: second grasps line for 'a1' (first at line 1)"},
      {"{\"id\":", ":1: "},
  };
  for (const Case& c : cases) {
    write_text(dir / "grasps.jsonl", c.text);
    EvalOptions o = options({});
    o.grasps = {dir / "grasps.jsonl"};
    EvalResult r = evaluate(records(), predictions(), o);
    EXPECT_FALSE(r.report) << c.text;
    ASSERT_EQ(r.errors.size(), 1u) << c.text;
    EXPECT_NE(r.errors[0].str().find((dir / "grasps.jsonl").string() + c.expected), std::string::npos)
        << r.errors[0].str();
  }
}

TEST(Grasps, OptionsAreChecked) {
  EvalOptions o = options({});
  o.grasps = {"a.jsonl", "b.jsonl"};
  EXPECT_NE(o.check().error().str().find("--grasps: 2 grasps files for 1 predictions files"), std::string::npos);
  o.grasps = {"a.jsonl"};
  o.thresholds = {0.9};
  EXPECT_NE(o.check().error().str().find("0.5 must be one of --thresholds"), std::string::npos);
  o.by = {"ambiguous"};
  o.thresholds = {0.5};
  EXPECT_NE(o.check().error().str().find("unknown breakdown 'ambiguous'"), std::string::npos);
}

// Table 4 in LaTeX: per method "object discovery / success rate" for Ambiguous, Non-Ambiguous, Total.
TEST(Grasps, LatexTable4) {
  TempDir dir;
  write_text(dir / "grasps.jsonl", "{\"id\":\"a1\",\"failure\":\"none\"}\n{\"id\":\"n1\",\"failure\":\"none\"}\n");
  EvalOptions o = options({"ambiguity", "split"});
  o.grasps = {dir / "grasps.jsonl"};
  EvalResult r = evaluate(records(), predictions(), o);
  ASSERT_TRUE(r.report);
  const std::string tex = render_report(*r.report, ReportFormat::kLatex);
  EXPECT_NE(tex.find("& Ambiguous & Non-Ambiguous & Total"), std::string::npos) << tex;
  EXPECT_NE(tex.find("Object Discovery / Success Rate"), std::string::npos) << tex;
  // a: 1/2 found, 1/2 grasped; non: 2/3 found, 1/3 grasped; total: 3/5, 2/5.
  EXPECT_NE(tex.find("    m & 50 / 50 & 67 / 33 & 60 / 40 \\\\"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\label{tab:online}"), std::string::npos);
}

}  // namespace
}  // namespace imdial::eval
