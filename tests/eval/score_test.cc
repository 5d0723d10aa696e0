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

TEST(IsHit, ThresholdIsInclusiveButEpsilonCounts) {
  // inter 50, union 100: IoU = 50 / (100 + 1e-6), a hair below 0.5 -> a miss at 0.5, as in the reference.
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {0, 0, 10, 5}, 0.5));
  const double v = iou({0, 0, 10, 10}, {0, 0, 10, 5});
  EXPECT_TRUE(is_hit({0, 0, 10, 10}, {0, 0, 10, 5}, v));  // IoU exactly at tau is a hit
}

TEST(IsHit, ThePapersRuleIsStrictlyGreater) {
  const Box target{0, 0, 10, 10};
  const Box half{0, 0, 10, 5};
  const double v = iou(half, target);
  EXPECT_TRUE(is_hit(half, target, v, HitRule::kReference));
  EXPECT_FALSE(is_hit(half, target, v, HitRule::kPaper));  // IoU == tau: not > tau
  EXPECT_TRUE(is_hit(half, target, v - 1e-12, HitRule::kPaper));
  // Touching boxes: IoU 0 > 0 is false as well, so at tau 0 both rules miss.
  EXPECT_FALSE(is_hit({0, 0, 10, 10}, {10, 0, 20, 10}, 0.0, HitRule::kPaper));
}

TEST(HitRule, NamesReadBack) {
  for (HitRule r : {HitRule::kPaper, HitRule::kReference}) EXPECT_EQ(*parse_hit_rule(to_string(r)), r);
  EXPECT_EQ(parse_hit_rule("strict").error().message, "unknown hit rule 'strict' (paper, reference)");
}

TEST(Accuracy, NoPredictionIsAMiss) {
  const Box target{0, 0, 10, 10};
  EXPECT_FALSE(accuracy_hit(std::nullopt, target, 0.1));
  EXPECT_TRUE(accuracy_hit(Box{0, 0, 10, 9}, target, 0.5));
  EXPECT_FALSE(accuracy_hit(Box{0, 0, 10, 9}, target, 0.9));  // IoU 90 / 100.000001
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
