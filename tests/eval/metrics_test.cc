// Metrics with hand-computed expectations: Acc@tau through imdial::is_hit (edge cases included),
// the upper bound per round count, communicative efficiency, missing predictions, breakdowns.
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures.h"
#include "imdial/eval/evaluate.h"
#include "imdial/formats/box.h"

namespace imdial::eval {
namespace {

using testing::make_prediction;
using testing::make_record;

const Box kTarget{0, 0, 10, 10};  // area 100

Report eval_ok(const std::vector<Record>& recs, const std::vector<Prediction>& preds, EvalOptions o = {}) {
  EvalResult r = evaluate(recs, preds, o);
  EXPECT_TRUE(r.errors.empty()) << (r.errors.empty() ? "" : r.errors[0].str());
  EXPECT_TRUE(r.report.has_value());
  return r.report ? *r.report : Report{};
}

TEST(Accuracy, EdgeCasesFollowTheReferenceHitRuleInFloat32) {
  // The default: the reference's float32 arithmetic (score_test.cc works each IoU by hand).
  // One dialogue per case, all with the same target [0,0,10,10].
  std::vector<Record> recs;
  for (int i = 0; i < 7; ++i) recs.push_back(make_record("d" + std::to_string(i), Split::kVal, kTarget));
  std::vector<Prediction> preds = {
      make_prediction("d0", Box{0, 0, 10, 10}),   // identical: IoU 100 / fl(100 + 1e-6) = 1 exactly
      make_prediction("d1", Box{10, 0, 20, 10}),  // touching edge: zero overlap width -> never a hit
      make_prediction("d2", Box{5, 5, 5, 5}),     // zero-area box inside the target
      make_prediction("d3", Box{0, 0, 10, 5}),    // IoU 50 / 100 = 0.5 exactly
      make_prediction("d4", Box{1, 0, 10, 10}),   // IoU fl(90 / 100) = fl(0.9), the float tau 0.9
      make_prediction("d5", std::nullopt),        // null: no prediction
      // d6: missing
  };
  EvalOptions o;
  o.thresholds = {0.1, 0.5, 0.9, 1.0};
  Report rep = eval_ok(recs, preds, o);
  EXPECT_EQ(rep.iou, IouArithmetic::kFloat32);
  const GroupRow* all = rep.find("m");
  ASSERT_NE(all, nullptr);
  EXPECT_EQ(all->n, 7);
  EXPECT_EQ(all->acc[0].k, 3);  // tau 0.1: d0, d3, d4
  EXPECT_EQ(all->acc[1].k, 3);  // tau 0.5: d0, d3 (the tie hits), d4
  EXPECT_EQ(all->acc[2].k, 2);  // tau 0.9: d0, d4 (the tie hits)
  EXPECT_EQ(all->acc[3].k, 1);  // tau 1.0: the identical box
}

TEST(Accuracy, EdgeCasesInDoubleArithmetic) {
  // --iou double: every step in double, so the reference's + 1e-6 always counts.
  // One dialogue per case, all with the same target [0,0,10,10].
  std::vector<Record> recs;
  for (int i = 0; i < 7; ++i) recs.push_back(make_record("d" + std::to_string(i), Split::kVal, kTarget));
  std::vector<Prediction> preds = {
      make_prediction("d0", Box{0, 0, 10, 10}),   // identical: IoU = 100 / (100 + 1e-6) < 1
      make_prediction("d1", Box{10, 0, 20, 10}),  // touching edge: zero overlap width -> never a hit
      make_prediction("d2", Box{5, 5, 5, 5}),     // zero-area box inside the target
      make_prediction("d3", Box{0, 0, 10, 5}),    // nominal IoU 0.5, 50 / (100 + 1e-6) just below
      make_prediction("d4", Box{1, 0, 10, 10}),   // IoU 90 / 100 just below 0.9 by the epsilon
      make_prediction("d5", std::nullopt),        // null: no prediction
      // d6: missing
  };
  EvalOptions o;
  o.iou = IouArithmetic::kDouble;
  o.thresholds = {0.1, 0.5, 0.9, 1.0};
  Report rep = eval_ok(recs, preds, o);
  const GroupRow* all = rep.find("m");
  ASSERT_NE(all, nullptr);
  EXPECT_EQ(all->n, 7);
  EXPECT_EQ(all->missing, 1);
  // tau 0.1: d0, d3, d4 hit (d1 touches, d2 has zero area, d5 null, d6 missing).
  EXPECT_EQ(all->acc[0].k, 3);
  // tau 0.5: d0 and d4 (IoU 0.9 - eps); d3's 0.49999999 misses.
  EXPECT_EQ(all->acc[1].k, 2);
  // tau 0.9: only d0 (d4 is 90 / 100.000001).
  EXPECT_EQ(all->acc[2].k, 1);
  // tau 1.0: nothing, not even the identical box.
  EXPECT_EQ(all->acc[3].k, 0);
  EXPECT_DOUBLE_EQ(all->acc[0].rate(), 3.0 / 7.0);
  ASSERT_EQ(rep.missing.size(), 1u);
  EXPECT_EQ(rep.missing[0].id, "d6");
  EXPECT_EQ(report_exit_code(rep), ExitCode::kFindings);
}

TEST(Accuracy, IouExactlyAtTauIsAHit) {
  const Box pred{0, 0, 10, 4};  // inter 40, union 100
  std::vector<Record> recs = {make_record("a", Split::kVal, kTarget)};
  {
    // float32: IoU fl(40 / 100) = fl(0.4); tau 0.4 casts to the same float, one float ulp above misses.
    EvalOptions o;
    o.thresholds = {0.4, std::nextafter(0.4f, 1.0f)};
    Report rep = eval_ok(recs, {make_prediction("a", pred)}, o);
    EXPECT_EQ(rep.find("m")->acc[0].k, 1);
    EXPECT_EQ(rep.find("m")->acc[1].k, 0);
  }
  {
    // double: tau at the double IoU hits, one double ulp above misses.
    const double tau = iou(pred, kTarget);
    EvalOptions o;
    o.iou = IouArithmetic::kDouble;
    o.thresholds = {tau, std::nextafter(tau, 1.0)};
    Report rep = eval_ok(recs, {make_prediction("a", pred)}, o);
    EXPECT_EQ(rep.find("m")->acc[0].k, 1);  // iou >= tau
    EXPECT_EQ(rep.find("m")->acc[1].k, 0);  // one ulp above: miss
  }
}

TEST(Accuracy, ZeroAreaTargetNeverHits) {
  std::vector<Record> recs = {make_record("z", Split::kVal, Box{5, 5, 5, 5})};
  EvalOptions o;
  o.thresholds = {0.1};
  Report rep = eval_ok(recs, {make_prediction("z", Box{5, 5, 5, 5})}, o);
  EXPECT_EQ(rep.find("m")->acc[0].k, 0);
}

TEST(Accuracy, InvertedPredictionIsAValidMiss) {
  std::vector<Record> recs = {make_record("i", Split::kVal, kTarget)};
  EvalOptions o;
  o.thresholds = {0.1};
  Report rep = eval_ok(recs, {make_prediction("i", Box{10, 10, 0, 0})}, o);
  EXPECT_EQ(rep.find("m")->acc[0].k, 0);
  EXPECT_EQ(rep.find("m")->missing, 0);
}

Prediction with_rounds(const std::string& id, std::vector<std::optional<Box>> boxes, std::vector<std::vector<Box>> cands) {
  Prediction p = make_prediction(id, boxes.back());
  for (std::size_t i = 0; i < boxes.size(); ++i) p.rounds.push_back({boxes[i], cands[i], "", ""});
  return p;
}

TEST(UpperBoundAndEfficiency, HandComputed) {
  const Box good{0, 0, 10, 10}, near{0, 0, 10, 6}, bad{50, 50, 60, 60};
  std::vector<Record> recs;
  for (int i = 0; i < 4; ++i) recs.push_back(make_record("e" + std::to_string(i), Split::kTestSeen, kTarget));
  std::vector<Prediction> preds = {
      // Ends after 2 interactions; the target enters the candidates in round 2.
      with_rounds("e0", {bad, good, good}, {{bad}, {bad, good}, {bad, good}}),
      // Never IoU > 0.5: T = 3; `near` (IoU 0.6) only joins the candidates in round 3.
      with_rounds("e1", {bad, bad, bad}, {{bad}, {bad}, {bad, near}}),
      // Ends at once.
      with_rounds("e2", {near, near, near}, {{near}, {near}, {near}}),
      // Only 1 round (stopped early): the upper bound keeps its round-1 set for t = 2, 3.
      with_rounds("e3", {good}, {{good}}),
  };
  EvalOptions o;
  o.thresholds = {0.5, 0.9};
  Report rep = eval_ok(recs, preds, o);
  const GroupRow* g = rep.find("m");
  ASSERT_NE(g, nullptr);
  ASSERT_EQ(g->upper.size(), 3u);
  // t=1: e2 (near, 0.6) and e3 at 0.5; e3 only at 0.9.
  EXPECT_EQ(g->upper[0][0].k, 2);
  EXPECT_EQ(g->upper[0][1].k, 1);
  // t=2: + e0.
  EXPECT_EQ(g->upper[1][0].k, 3);
  EXPECT_EQ(g->upper[1][1].k, 2);
  // t=3: + e1 (near) at 0.5 only.
  EXPECT_EQ(g->upper[2][0].k, 4);
  EXPECT_EQ(g->upper[2][1].k, 2);
  ASSERT_TRUE(g->efficiency.has_value());
  // e0: 2, e1: 3 (never), e2: 1, e3: 1.
  EXPECT_EQ(g->efficiency->n, 4);
  EXPECT_DOUBLE_EQ(g->efficiency->mean, (2 + 3 + 1 + 1) / 4.0);
  EXPECT_EQ(g->efficiency->histogram, (std::vector<std::int64_t>{2, 1, 1}));
}

TEST(UpperBoundAndEfficiency, MissingCountsAsTRounds) {
  std::vector<Record> recs = {make_record("a", Split::kVal, kTarget), make_record("b", Split::kVal, kTarget)};
  std::vector<Prediction> preds = {with_rounds("a", {kTarget, kTarget}, {{kTarget}, {kTarget}})};
  Report rep = eval_ok(recs, preds);
  const GroupRow* g = rep.find("m");
  EXPECT_DOUBLE_EQ(g->efficiency->mean, (1 + 2) / 2.0);
  EXPECT_EQ(g->upper[1][0].k, 1);
  EXPECT_EQ(g->upper[1][0].n, 2);
}

TEST(UpperBoundAndEfficiency, PaperAndReferenceRulesDifferOnlyAtExactlyHalf) {
  const Box unit{0, 0, 1, 1};
  const Box half{0, 0, 0.5000005, 1};  // iou = 0.5000005 / (1 + 1e-6) == 0.5 in doubles
  ASSERT_EQ(iou(half, unit), 0.5);
  std::vector<Record> recs = {make_record("h", Split::kVal, unit)};
  std::vector<Prediction> preds = {with_rounds("h", {half, unit}, {{half}, {half, unit}})};
  EvalOptions o;
  Report paper = eval_ok(recs, preds, o);
  EXPECT_DOUBLE_EQ(paper.find("m")->efficiency->mean, 2.0);  // IoU > 0.5 needed: round 2
  o.efficiency = HitRule::kReference;
  Report reference = eval_ok(recs, preds, o);
  EXPECT_DOUBLE_EQ(reference.find("m")->efficiency->mean, 1.0);  // IoU >= 0.5 suffices
}

TEST(Breakdowns, BySplitAndCategoryWithCounts) {
  std::vector<Record> recs = {make_record("v0", Split::kVal, kTarget, "cup"),
                              make_record("v1", Split::kVal, kTarget, "scissors"),
                              make_record("s0", Split::kTestSeen, kTarget, "cup"),
                              make_record("u0", Split::kTestUnseen, kTarget, "")};
  std::vector<Prediction> preds = {make_prediction("v0", kTarget), make_prediction("v1", Box{50, 50, 60, 60}),
                                   make_prediction("s0", kTarget)};
  EvalOptions o;
  o.by = {"split", "category"};
  Report rep = eval_ok(recs, preds, o);
  // test-unseen has no prediction at all: not evaluated (a note), not missing.
  EXPECT_TRUE(rep.missing.empty());
  ASSERT_EQ(rep.notes.size(), 1u);
  EXPECT_NE(rep.notes[0].find("test-unseen"), std::string::npos);
  EXPECT_EQ(rep.find("m")->n, 3);
  EXPECT_EQ(rep.find("m")->acc[0].k, 2);
  EXPECT_EQ(rep.find("m", "val")->acc[0].k, 1);
  EXPECT_EQ(rep.find("m", "val")->n, 2);
  EXPECT_EQ(rep.find("m", "test-seen")->acc[0].k, 1);
  EXPECT_EQ(rep.find("m", "test-unseen"), nullptr);
  EXPECT_EQ(rep.find("m", "all", "cup")->n, 2);
  EXPECT_EQ(rep.find("m", "all", "cup")->acc[0].k, 2);
  EXPECT_EQ(rep.find("m", "all", "scissors")->acc[0].k, 0);
  EXPECT_EQ(rep.find("m", "all", "(unknown)"), nullptr);  // its only record is not evaluated
}

TEST(Breakdowns, MethodsAreSeparateAndCompared) {
  std::vector<Record> recs;
  std::vector<Prediction> preds;
  // 10 dialogues: A hits 0..7, B hits 0..2 and 8: a_only = 5 (3..7), b_only = 1 (8).
  for (int i = 0; i < 10; ++i) {
    recs.push_back(make_record("r" + std::to_string(i), Split::kVal, kTarget));
    preds.push_back(make_prediction("r" + std::to_string(i), i < 8 ? kTarget : Box{50, 50, 60, 60}, "A"));
    preds.push_back(make_prediction("r" + std::to_string(i), (i < 3 || i == 8) ? kTarget : Box{50, 50, 60, 60}, "B"));
  }
  EvalOptions o;
  o.thresholds = {0.5};
  o.bootstrap = 200;
  Report rep = eval_ok(recs, preds, o);
  EXPECT_EQ(rep.methods, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(rep.find("A")->acc[0].k, 8);
  EXPECT_EQ(rep.find("B")->acc[0].k, 4);
  ASSERT_EQ(rep.comparisons.size(), 1u);
  const Comparison& c = rep.comparisons[0];
  EXPECT_EQ(c.n, 10);
  EXPECT_EQ(c.a_only, 5);
  EXPECT_EQ(c.b_only, 1);
  EXPECT_DOUBLE_EQ(c.difference, 0.4);
  EXPECT_DOUBLE_EQ(c.mcnemar_p, 0.21875);  // 2 * (1 + 6) / 64
  ASSERT_TRUE(c.bootstrap.has_value());
  EXPECT_LE(c.bootstrap->interval.low, 0.4);
  EXPECT_GE(c.bootstrap->interval.high, 0.4);
}

TEST(Errors, UnknownIdsAndDuplicatesAreReportedByLine) {
  std::vector<Record> recs = {make_record("a", Split::kVal, kTarget)};
  Prediction p1 = make_prediction("a", kTarget), p2 = make_prediction("a", kTarget), p3 = make_prediction("nope", kTarget);
  p1.file = p2.file = p3.file = "runs/m.jsonl";
  p1.line = 1;
  p2.line = 2;
  p3.line = 3;
  EvalResult r = evaluate(recs, {p1, p2, p3}, {});
  EXPECT_FALSE(r.report.has_value());
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_EQ(r.errors[0].str(), "runs/m.jsonl:2: id: second prediction for 'a' of method 'm' (first at runs/m.jsonl:1)");
  EXPECT_EQ(r.errors[1].str(), "runs/m.jsonl:3: id: 'nope' is not a record of the dataset");
}

TEST(Errors, OptionsAreChecked) {
  EvalOptions o;
  o.thresholds = {0};
  EXPECT_FALSE(o.check().ok());
  o.thresholds = {0.5};
  o.by = {"colour"};
  EXPECT_FALSE(o.check().ok());
  o.by = {};
  o.compare = {"A"};
  EXPECT_FALSE(o.check().ok());
  o.compare = {"A", "B"};
  EXPECT_TRUE(o.check().ok());
}

}  // namespace
}  // namespace imdial::eval
