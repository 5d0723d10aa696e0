#include "imdial/eval/score.h"

#include <algorithm>

namespace imdial::eval {

namespace {

// The scoring settings' names, both ways, from one table each.
template <class T>
struct Named {
  T value;
  std::string_view name;
};
constexpr Named<HitRule> kHitRules[] = {{HitRule::kPaper, "paper"}, {HitRule::kReference, "reference"}};
constexpr Named<IouArithmetic> kIouArithmetics[] = {{IouArithmetic::kFloat32, "float32"}, {IouArithmetic::kDouble, "double"}};

template <class T, std::size_t N>
Result<T> parse_named(std::string_view text, const Named<T> (&table)[N], std::string_view what) {
  std::string names;
  for (const Named<T>& n : table) {
    if (n.name == text) return n.value;
    names += (names.empty() ? "" : ", ") + std::string(n.name);
  }
  return make_error("unknown " + std::string(what) + " '" + std::string(text) + "' (" + names + ")");
}

template <class T, std::size_t N>
std::string_view name_of(T value, const Named<T> (&table)[N]) {
  for (const Named<T>& n : table)
    if (n.value == value) return n.name;
  return "?";
}

}  // namespace

Result<HitRule> parse_hit_rule(std::string_view text) { return parse_named(text, kHitRules, "hit rule"); }
std::string_view to_string(HitRule rule) { return name_of(rule, kHitRules); }

Result<IouArithmetic> parse_iou_arithmetic(std::string_view text) {
  return parse_named(text, kIouArithmetics, "IoU arithmetic");
}
std::string_view to_string(IouArithmetic arithmetic) { return name_of(arithmetic, kIouArithmetics); }

namespace {

// The reference's steps (OFA's _calculate_ap_score on the notebook's float32 tensors), in its
// order: corners, areas, the intersection, (area_p + area_t - inter) + 1e-6, the quotient. Each
// operation on floats rounds to float (C++ float arithmetic, no contraction under ISO C++), as
// each tensor operation does. The intersection is clamped at 0 as formats' iou clamps it, which
// changes no hit: the reference rule also needs a positive width and height.
ScoredOverlap float32_overlap(const Box& p, const Box& t) {
  const float px1 = static_cast<float>(p.x1), py1 = static_cast<float>(p.y1);
  const float px2 = static_cast<float>(p.x2), py2 = static_cast<float>(p.y2);
  const float tx1 = static_cast<float>(t.x1), ty1 = static_cast<float>(t.y1);
  const float tx2 = static_cast<float>(t.x2), ty2 = static_cast<float>(t.y2);
  const float w = std::min(px2, tx2) - std::max(px1, tx1);
  const float h = std::min(py2, ty2) - std::max(py1, ty1);
  const float area_p = (px2 - px1) * (py2 - py1);
  const float area_t = (tx2 - tx1) * (ty2 - ty1);
  const float inter = std::max(w, 0.0f) * std::max(h, 0.0f);
  const float denominator = area_p + area_t - inter + 1e-6f;
  return {w, h, inter / denominator};
}

}  // namespace

ScoredOverlap scored_overlap(const Box& prediction, const Box& target, IouArithmetic arithmetic) {
  if (arithmetic == IouArithmetic::kFloat32) return float32_overlap(prediction, target);
  const Overlap o = overlap(prediction, target);
  return {o.width, o.height, iou(prediction, target)};
}

bool is_hit(const Box& prediction, const Box& target, double tau, HitRule rule, IouArithmetic arithmetic) {
  const ScoredOverlap s = scored_overlap(prediction, target, arithmetic);
  // The reference compares a float32 tensor with a Python float, which PyTorch casts to float32.
  const double threshold = arithmetic == IouArithmetic::kFloat32 ? static_cast<double>(static_cast<float>(tau)) : tau;
  if (rule == HitRule::kPaper) return s.iou > threshold;
  return s.iou >= threshold && s.width > 0 && s.height > 0;
}

bool accuracy_hit(const std::optional<Box>& prediction, const Box& target, double tau, HitRule rule,
                  IouArithmetic arithmetic) {
  return prediction && is_hit(*prediction, target, tau, rule, arithmetic);
}

bool upper_bound_hit(std::span<const Box> candidates, const Box& target, double tau, HitRule rule,
                     IouArithmetic arithmetic) {
  return std::any_of(candidates.begin(), candidates.end(),
                     [&](const Box& c) { return is_hit(c, target, tau, rule, arithmetic); });
}

std::optional<int> ending_round(std::span<const std::optional<Box>> round_predictions, const Box& target,
                                HitRule rule, IouArithmetic arithmetic) {
  for (std::size_t k = 0; k < round_predictions.size(); ++k)
    if (accuracy_hit(round_predictions[k], target, kEfficiencyTau, rule, arithmetic)) return static_cast<int>(k + 1);
  return std::nullopt;
}

PredictionScore score_prediction(const Prediction& p, const Box& target, std::span<const double> thresholds,
                                 HitRule efficiency, IouArithmetic arithmetic) {
  const HitRule accuracy = HitRule::kReference;
  PredictionScore s;
  s.present = true;
  for (std::size_t i = 0; i < thresholds.size(); ++i)
    if (accuracy_hit(p.box, target, thresholds[i], accuracy, arithmetic)) s.hits |= static_cast<std::uint16_t>(1u << i);
  // Callers reject longer predictions (the evaluator reports them); the clamp only keeps this
  // function within its arrays.
  const std::size_t T = std::min(p.rounds.size(), PredictionScore::kMaxRounds);
  s.rounds = static_cast<std::uint8_t>(T);
  if (T == 0) return s;
  std::array<std::optional<Box>, PredictionScore::kMaxRounds> round_predictions;
  for (std::size_t k = 0; k < T; ++k) round_predictions[k] = p.rounds[k].box;
  const auto end = ending_round(std::span(round_predictions.data(), T), target, efficiency, arithmetic);
  s.interactions = static_cast<std::uint8_t>(end ? *end : static_cast<int>(T));
  for (std::size_t t = 0; t < T; ++t) {
    std::uint16_t mask = 0;
    for (std::size_t i = 0; i < thresholds.size(); ++i)
      if (upper_bound_hit(p.rounds[t].candidates, target, thresholds[i], accuracy, arithmetic))
        mask |= static_cast<std::uint16_t>(1u << i);
    s.upper[t] = mask;
  }
  return s;
}

}  // namespace imdial::eval
