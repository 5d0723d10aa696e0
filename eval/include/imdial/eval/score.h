// The paper's metrics for one dialogue, one function each (definitions: eval/README.md,
// "Metrics"). Every number imdial reports about hits is computed here: `imdial eval`, the
// runtime's run summary, its sweep (Figure 4) and a trace's first hit round all call these
// functions, so they cannot disagree. The hit rule, how IoU is compared with the threshold, is a
// parameter of each.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "imdial/eval/predictions.h"
#include "imdial/formats/box.h"
#include "imdial/formats/error.h"

namespace imdial::eval {

// When a box counts as finding the target at threshold tau.
enum class HitRule {
  kReference,  // the reference code: IoU >= tau and a positive overlap width and height
  kPaper,      // the paper's text: IoU > tau
};
Result<HitRule> parse_hit_rule(std::string_view text);  // "reference" or "paper"
std::string_view to_string(HitRule rule);

// How the IoU that decides a hit is computed.
enum class IouArithmetic {
  // The reference notebook's: its boxes are float32 tensors, so every step (corners, areas, the
  // union, the `+ 1e-6`, the quotient) rounds to float32 and tau is cast to float32 for the
  // comparison. The `+ 1e-6` vanishes once the union is >= 32 px^2, so exact ties hit: [0,0,10,10]
  // against [0,0,10,20] has IoU exactly 0.5.
  kFloat32,
  // Every step in double (formats/box.h iou): the `+ 1e-6` stays, and that tie is 0.4999999975.
  kDouble,
};
inline constexpr IouArithmetic kDefaultIouArithmetic = IouArithmetic::kFloat32;
Result<IouArithmetic> parse_iou_arithmetic(std::string_view text);  // "float32" or "double"
std::string_view to_string(IouArithmetic arithmetic);

// The overlap of a prediction with the target as the hit rule sees it: the intersection's width
// and height (negative when the boxes are apart) and the IoU, each in `arithmetic`.
struct ScoredOverlap {
  double width = 0, height = 0, iou = 0;
};
ScoredOverlap scored_overlap(const Box& prediction, const Box& target, IouArithmetic arithmetic);

// A dialogue ends (communicative efficiency) at the first prediction that hits r* at this
// threshold, under the efficiency rule (EvalOptions::efficiency, the paper's by default).
inline constexpr double kEfficiencyTau = 0.5;
inline constexpr HitRule kDefaultEfficiencyRule = HitRule::kPaper;

// The IoU, in `arithmetic`, compared with tau under `rule`.
bool is_hit(const Box& prediction, const Box& target, double tau, HitRule rule = HitRule::kReference,
            IouArithmetic arithmetic = kDefaultIouArithmetic);

// Acc@tau of one dialogue: its final prediction hits r*; no prediction is a miss.
bool accuracy_hit(const std::optional<Box>& prediction, const Box& target, double tau,
                  HitRule rule = HitRule::kReference, IouArithmetic arithmetic = kDefaultIouArithmetic);

// The upper bound after a round: some box of that round's candidate set hits r*.
bool upper_bound_hit(std::span<const Box> candidates, const Box& target, double tau,
                     HitRule rule = HitRule::kReference, IouArithmetic arithmetic = kDefaultIouArithmetic);

// Communicative efficiency: the 1-based round whose prediction first hits r* at kEfficiencyTau
// under `rule` (the dialogue ends there), or nullopt when none does (it then counts as T).
std::optional<int> ending_round(std::span<const std::optional<Box>> round_predictions, const Box& target,
                                HitRule rule = kDefaultEfficiencyRule,
                                IouArithmetic arithmetic = kDefaultIouArithmetic);

// Everything the evaluator keeps of one prediction, at up to 16 thresholds and 16 rounds.
struct PredictionScore {
  static constexpr std::size_t kMaxThresholds = 16;
  static constexpr std::size_t kMaxRounds = 16;
  bool present = false;            // a prediction was scored
  std::uint16_t hits = 0;          // bit i: accuracy_hit at thresholds[i]
  std::uint8_t interactions = 0;   // 1..T (T when no round ends the dialogue); 0 = no rounds
  std::uint8_t rounds = 0;         // rounds in the prediction
  std::array<std::uint16_t, kMaxRounds> upper{};  // [t - 1]: bit i = upper_bound_hit at thresholds[i]

  bool hit(std::size_t threshold) const { return (hits >> threshold) & 1u; }
  // The upper bound at round count t (1-based): a dialogue with fewer rounds keeps its last set.
  bool upper_bound(std::size_t t, std::size_t threshold) const {
    return rounds > 0 && (upper[std::min<std::size_t>(t, rounds) - 1] >> threshold) & 1u;
  }
};

// Scores one prediction against its target at `thresholds` (at most kMaxThresholds; a prediction
// with more than kMaxRounds rounds is the caller's error to report).
PredictionScore score_prediction(const Prediction& prediction, const Box& target, std::span<const double> thresholds,
                                 HitRule efficiency = kDefaultEfficiencyRule,
                                 IouArithmetic arithmetic = kDefaultIouArithmetic);

}  // namespace imdial::eval
