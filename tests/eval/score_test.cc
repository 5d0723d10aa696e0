// The metrics of one dialogue (eval/score.h): the hit rule with hand-computed cases, and each
// metric function on its own. The evaluator's totals over these are in metrics_test.cc.
#include "imdial/eval/score.h"

#include <gtest/gtest.h>

#include <vector>

namespace imdial::eval {
namespace {

TEST(IsHit, TouchingBoxesNeverHit) { EXPECT_FALSE(is_hit({0, 0, 10, 10}, {10, 0, 20, 10}, 0.0)); }

TEST(IsHit, NeedsPositiveOverlapEvenAtThresholdZero) {
  // Overlap in x but none in y: IoU 0 >= 0, yet not a hit.
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {5, 10, 15, 20}, 0.0));
  EXPECT_TRUE(is_hit({0, 0, 10, 10}, {5, 5, 15, 15}, 0.0));
}

TEST(IsHit, ZeroAreaBoxesNeverHit) {
  EXPECT_FALSE(is_hit({5, 5, 5, 5}, {5, 5, 5, 5}, 0.0));
  EXPECT_FALSE(is_hit({5, 0, 5, 10}, {0, 0, 10, 10}, 0.0));
}

// The default arithmetic is the reference's float32 (score.h, IouArithmetic). Each case below is
// worked by hand in float32: corners and areas are exact small integers; the union u = a_p + a_t -
// inter is exact, and u + 1e-6 rounds back to u once half of u's ulp (2^(e-24) for u in [2^e,
// 2^(e+1))) exceeds 1e-6, i.e. for u >= 32; below that the epsilon stays.
TEST(IsHit, Float32TieAtHalfHits) {
  // inter 100, u = 100 + 200 - 100 = 200 >= 32: IoU = 100 / 200 = 0.5 exactly; tau 0.5f = 0.5.
  const ScoredOverlap s = scored_overlap({0, 0, 10, 10}, {0, 0, 10, 20}, IouArithmetic::kFloat32);
  EXPECT_EQ(s.iou, 0.5);
  EXPECT_TRUE(is_hit({0, 0, 10, 10}, {0, 0, 10, 20}, 0.5));
  // The same in double: 100 / 200.000001 = 0.4999999975, a miss.
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {0, 0, 10, 20}, 0.5, HitRule::kReference, IouArithmetic::kDouble));
  // inter 50, u = 100: 0.5 exactly in float32 (a hit); 50 / 100.000001 in double (a miss).
  EXPECT_TRUE(is_hit({0, 0, 10, 10}, {0, 0, 10, 5}, 0.5));
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {0, 0, 10, 5}, 0.5, HitRule::kReference, IouArithmetic::kDouble));
}

TEST(IsHit, Float32TieAtNineTenthsHits) {
  // inter 90, u = 100 + 90 - 90 = 100: IoU = fl(90 / 100) = fl(0.9) = 0.89999997615814208984375,
  // and tau 0.9 is cast to the same float: a hit. In double 90 / 100.000001 < 0.9: a miss.
  const ScoredOverlap s = scored_overlap({0, 0, 10, 9}, {0, 0, 10, 10}, IouArithmetic::kFloat32);
  EXPECT_EQ(s.iou, 0.89999997615814208984375);
  EXPECT_TRUE(is_hit({0, 0, 10, 9}, {0, 0, 10, 10}, 0.9));
  EXPECT_FALSE(is_hit({0, 0, 10, 9}, {0, 0, 10, 10}, 0.9, HitRule::kReference, IouArithmetic::kDouble));
}

TEST(IsHit, Float32IdenticalBoxesHaveIouOneOnceTheUnionIsLarge) {
  // [0,0,10,10] twice: u = 100, 100 + 1e-6 rounds to 100 (half an ulp of 100 is 3.8e-6): IoU 1,
  // a hit at tau 1. In double 100 / 100.000001 < 1.
  EXPECT_EQ(scored_overlap({0, 0, 10, 10}, {0, 0, 10, 10}, IouArithmetic::kFloat32).iou, 1.0);
  EXPECT_TRUE(is_hit({0, 0, 10, 10}, {0, 0, 10, 10}, 1.0));
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {0, 0, 10, 10}, 1.0, HitRule::kReference, IouArithmetic::kDouble));
  // [0,0,2,2] twice: u = 4 < 32, 4 + 1e-6 rounds to 4 + 2^-21 (ulp 2^-21 = 4.8e-7):
  // IoU = fl(4 / 4.000000477) = 1 - 2^-22 < 1, a miss at tau 1 in float32 too.
  EXPECT_EQ(scored_overlap({0, 0, 2, 2}, {0, 0, 2, 2}, IouArithmetic::kFloat32).iou, 1.0 - 0x1p-22);
  EXPECT_FALSE(is_hit({0, 0, 2, 2}, {0, 0, 2, 2}, 1.0));
}

TEST(IsHit, Float32SmallUnionKeepsTheEpsilon) {
  // inter 8, u = 8 + 16 - 8 = 16 < 32: 16 + 1e-6 rounds to 16 + 2^-19, IoU = fl(8 / 16.0000019)
  // = 0.5 - 2^-24 < 0.5: a miss at 0.5 even in float32.
  EXPECT_EQ(scored_overlap({0, 0, 4, 2}, {0, 0, 4, 4}, IouArithmetic::kFloat32).iou, 0.5 - 0x1p-24);
  EXPECT_FALSE(is_hit({0, 0, 4, 2}, {0, 0, 4, 4}, 0.5));
}

TEST(IsHit, Float32ZeroWidthOverlapNeverHits) {
  // Touching in x: width 0, IoU 0 >= 0 but no positive width: a miss at tau 0 in both rules.
  const ScoredOverlap s = scored_overlap({0, 0, 10, 10}, {10, 0, 20, 10}, IouArithmetic::kFloat32);
  EXPECT_EQ(s.width, 0.0);
  EXPECT_EQ(s.iou, 0.0);
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {10, 0, 20, 10}, 0.0));
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {10, 0, 20, 10}, 0.0, HitRule::kPaper));
}

TEST(IsHit, DoubleThresholdIsInclusiveButEpsilonCounts) {
  // --iou double: inter 50, union 100: IoU = 50 / (100 + 1e-6), a hair below 0.5 -> a miss at 0.5.
  const IouArithmetic d = IouArithmetic::kDouble;
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {0, 0, 10, 5}, 0.5, HitRule::kReference, d));
  const double v = iou({0, 0, 10, 10}, {0, 0, 10, 5});
  EXPECT_TRUE(is_hit({0, 0, 10, 10}, {0, 0, 10, 5}, v, HitRule::kReference, d));  // IoU exactly at tau is a hit
}

TEST(IsHit, ThePapersRuleIsStrictlyGreater) {
  const Box target{0, 0, 10, 10};
  const Box half{0, 0, 10, 5};
  // float32: IoU 0.5 exactly.
  EXPECT_TRUE(is_hit(half, target, 0.5, HitRule::kReference));
  EXPECT_FALSE(is_hit(half, target, 0.5, HitRule::kPaper));  // IoU == tau: not > tau
  EXPECT_TRUE(is_hit(half, target, 0.49, HitRule::kPaper));
  // double: the same at the double IoU.
  const IouArithmetic d = IouArithmetic::kDouble;
  const double v = iou(half, target);
  EXPECT_TRUE(is_hit(half, target, v, HitRule::kReference, d));
  EXPECT_FALSE(is_hit(half, target, v, HitRule::kPaper, d));
  EXPECT_TRUE(is_hit(half, target, v - 1e-12, HitRule::kPaper, d));
  // Touching boxes: IoU 0 > 0 is false as well, so at tau 0 both rules miss.
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {10, 0, 20, 10}, 0.0, HitRule::kPaper, d));
}

TEST(IouArithmetic, NamesReadBack) {
  for (IouArithmetic a : {IouArithmetic::kFloat32, IouArithmetic::kDouble})
    EXPECT_EQ(*parse_iou_arithmetic(to_string(a)), a);
  EXPECT_EQ(kDefaultIouArithmetic, IouArithmetic::kFloat32);
  EXPECT_EQ(parse_iou_arithmetic("half").error().message, "unknown IoU arithmetic 'half' (float32, double)");
}

TEST(HitRule, NamesReadBack) {
  for (HitRule r : {HitRule::kPaper, HitRule::kReference}) EXPECT_EQ(*parse_hit_rule(to_string(r)), r);
  EXPECT_EQ(parse_hit_rule("strict").error().message, "unknown hit rule 'strict' (paper, reference)");
}

TEST(Accuracy, NoPredictionIsAMiss) {
  const Box target{0, 0, 10, 10};
  EXPECT_FALSE(accuracy_hit(std::nullopt, target, 0.1));
  EXPECT_TRUE(accuracy_hit(Box{0, 0, 10, 9}, target, 0.5));
  EXPECT_TRUE(accuracy_hit(Box{0, 0, 10, 9}, target, 0.9));  // float32: fl(90 / 100) = fl(0.9)
  EXPECT_FALSE(accuracy_hit(Box{0, 0, 10, 9}, target, 0.9, HitRule::kReference, IouArithmetic::kDouble));
}

TEST(UpperBound, SomeCandidateHits) {
  const Box target{0, 0, 10, 10};
  const std::vector<Box> none = {{20, 20, 30, 30}, {0, 0, 10, 4}};
  EXPECT_FALSE(upper_bound_hit(none, target, 0.5));
  EXPECT_FALSE(upper_bound_hit({}, target, 0.1));
  const std::vector<Box> one = {{20, 20, 30, 30}, {0, 0, 10, 6}};
  EXPECT_TRUE(upper_bound_hit(one, target, 0.5));
}

TEST(Efficiency, TheFirstRoundThatHitsEndsTheDialogue) {
  const Box target{0, 0, 10, 10};
  // Round 1 misses, round 2's nominal IoU 0.5 is a hair below it (the epsilon), round 3 has no
  // prediction, round 4 hits (IoU 0.8).
  const std::vector<std::optional<Box>> rounds = {Box{20, 20, 30, 30}, Box{0, 0, 10, 5}, std::nullopt,
                                                  Box{0, 0, 10, 8}};
  EXPECT_EQ(ending_round(rounds, target), 4);
  EXPECT_EQ(ending_round(std::vector<std::optional<Box>>(rounds.begin(), rounds.begin() + 3), target),
            std::nullopt);
  EXPECT_EQ(ending_round({}, target), std::nullopt);
}

TEST(Efficiency, TheRuleDecidesAtExactlyTheThreshold) {
  const Box unit{0, 0, 1, 1};
  const Box half{0, 0, 0.5000005, 1};  // iou = 0.5000005 / (1 + 1e-6) == 0.5 in doubles
  ASSERT_EQ(iou(half, unit), 0.5);
  const std::vector<std::optional<Box>> rounds = {half};
  EXPECT_EQ(ending_round(rounds, unit, HitRule::kReference), 1);
  EXPECT_EQ(ending_round(rounds, unit, HitRule::kPaper), std::nullopt);
  EXPECT_EQ(ending_round(rounds, unit), std::nullopt);  // the paper's rule is the default
}

TEST(ScorePrediction, EachMetricOfOneDialogue) {
  const Box target{0, 0, 10, 10};
  Prediction p;
  p.id = "d";
  p.box = Box{0, 0, 10, 9.5};  // IoU 0.95: hits at 0.5 and 0.9
  PredictedRound r1{Box{20, 20, 30, 30}, {{20, 20, 30, 30}, {0, 0, 10, 6}}, "", ""};
  PredictedRound r2{Box{0, 0, 10, 9.5}, {{20, 20, 30, 30}, {0, 0, 10, 6}, {0, 0, 10, 9.5}}, "", ""};
  p.rounds = {r1, r2};
  const std::vector<double> th = {0.5, 0.9};
  const PredictionScore s = score_prediction(p, target, th);
  EXPECT_TRUE(s.present);
  EXPECT_TRUE(s.hit(0));
  EXPECT_TRUE(s.hit(1));
  EXPECT_EQ(s.rounds, 2);
  EXPECT_EQ(s.interactions, 2);
  EXPECT_TRUE(s.upper_bound(1, 0));   // round 1 has [0,0,10,6]: IoU 0.6
  EXPECT_FALSE(s.upper_bound(1, 1));
  EXPECT_TRUE(s.upper_bound(2, 1));
  EXPECT_TRUE(s.upper_bound(3, 1));   // fewer rounds than asked: the last set is kept
  // No round ends the dialogue: it counts as T.
  p.rounds[1].box = Box{20, 20, 30, 30};
  EXPECT_EQ(score_prediction(p, target, th).interactions, 2);
  p.rounds[1].box = std::nullopt;
  p.rounds[0].box = Box{0, 0, 10, 9.5};
  EXPECT_EQ(score_prediction(p, target, th).interactions, 1);
  // Without rounds: no interactions and no upper bound.
  p.rounds.clear();
  const PredictionScore silent = score_prediction(p, target, th);
  EXPECT_EQ(silent.interactions, 0);
  EXPECT_FALSE(silent.upper_bound(1, 0));
}

}  // namespace
}  // namespace imdial::eval
