#include "imdial/eval/score.h"

namespace imdial::eval {

Result<HitRule> parse_hit_rule(std::string_view text) {
  if (text == "reference") return HitRule::kReference;
  if (text == "paper") return HitRule::kPaper;
  return make_error("unknown hit rule '" + std::string(text) + "' (paper, reference)");
}

std::string_view to_string(HitRule rule) { return rule == HitRule::kPaper ? "paper" : "reference"; }

bool is_hit(const Box& prediction, const Box& target, double tau, HitRule rule) {
  if (rule == HitRule::kPaper) return iou(prediction, target) > tau;
  const Overlap o = overlap(prediction, target);
  return iou(prediction, target) >= tau && o.width > 0 && o.height > 0;
}

bool accuracy_hit(const std::optional<Box>& prediction, const Box& target, double tau, HitRule rule) {
  return prediction && is_hit(*prediction, target, tau, rule);
}

bool upper_bound_hit(std::span<const Box> candidates, const Box& target, double tau, HitRule rule) {
  return std::any_of(candidates.begin(), candidates.end(),
                     [&](const Box& c) { return is_hit(c, target, tau, rule); });
}

std::optional<int> ending_round(std::span<const std::optional<Box>> round_predictions, const Box& target,
                                HitRule rule) {
  for (std::size_t k = 0; k < round_predictions.size(); ++k)
    if (accuracy_hit(round_predictions[k], target, kEfficiencyTau, rule)) return static_cast<int>(k + 1);
  return std::nullopt;
}

PredictionScore score_prediction(const Prediction& p, const Box& target, std::span<const double> thresholds,
                                 HitRule efficiency) {
  PredictionScore s;
  s.present = true;
  for (std::size_t i = 0; i < thresholds.size(); ++i)
    if (accuracy_hit(p.box, target, thresholds[i])) s.hits |= static_cast<std::uint16_t>(1u << i);
  // Callers reject longer predictions (the evaluator reports them); the clamp only keeps this
  // function within its arrays.
  const std::size_t T = std::min(p.rounds.size(), PredictionScore::kMaxRounds);
  s.rounds = static_cast<std::uint8_t>(T);
  if (T == 0) return s;
  std::array<std::optional<Box>, PredictionScore::kMaxRounds> round_predictions;
  for (std::size_t k = 0; k < T; ++k) round_predictions[k] = p.rounds[k].box;
  const auto end = ending_round(std::span(round_predictions.data(), T), target, efficiency);
  s.interactions = static_cast<std::uint8_t>(end ? *end : static_cast<int>(T));
  for (std::size_t t = 0; t < T; ++t) {
    std::uint16_t mask = 0;
    for (std::size_t i = 0; i < thresholds.size(); ++i)
      if (upper_bound_hit(p.rounds[t].candidates, target, thresholds[i])) mask |= static_cast<std::uint16_t>(1u << i);
    s.upper[t] = mask;
  }
  return s;
}

}  // namespace imdial::eval
