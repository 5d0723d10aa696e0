#include "question_strategy.h"

#include <algorithm>
#include <cmath>

#include "imdial/runtime/pragmatic.h"

namespace imdial::runtime {

double expected_posterior_entropy(double lambda, std::span<const double> vg, std::span<const double> prior,
                                  std::span<const double> yes, std::span<const double> no) {
  double p_yes = 0;
  for (std::size_t r = 0; r < vg.size(); ++r) {
    const double m = std::max(yes[r], no[r]);
    const double py = std::isfinite(m) ? std::exp(yes[r] - m) / (std::exp(yes[r] - m) + std::exp(no[r] - m)) : 0.5;
    p_yes += prior[r] * py;
  }
  return p_yes * entropy(pragmatic_posterior(lambda, yes, vg).posterior) +
         (1 - p_yes) * entropy(pragmatic_posterior(lambda, no, vg).posterior);
}

namespace {

// A question for every candidate, then A-int on a yes and a no to each. A backend that resolves
// question refs gets both in one trip; otherwise the probes wait for the questions.
Result<QuestionChoice> choose_by_infogain(const DialogueOptions& o, double lambda, const Dialogue& d,
                                          const std::vector<Box>& R, const std::vector<double>& V,
                                          const std::vector<bool>* allowed, bool chained, const ModuleTrip& trip) {
  const ModuleCall ask = ask_call(d, R);
  std::vector<std::string> questions;
  if (!chained) {
    auto qs = trip({ask});
    if (!qs) return qs.error();
    questions = (*qs)[0].questions;
  }
  std::vector<ModuleCall> probes;
  if (chained) probes.push_back(ask);
  for (std::size_t k = 0; k < R.size(); ++k)
    for (const std::string* a : {&o.probe_yes, &o.probe_no}) {
      ModuleCall p = interpret_call(R, chained ? std::string() : questions[k], *a);
      if (chained) p.question_from = QuestionRef{0, static_cast<int>(k)};
      probes.push_back(std::move(p));
    }
  auto ps = trip(probes);
  if (!ps) return ps.error();
  if (chained) {
    questions = (*ps)[0].questions;
    ps->erase(ps->begin());
  }
  QuestionChoice out;
  const auto prior = softmax(V);
  out.expected_entropy.assign(R.size(), 0);
  for (std::size_t k = 0; k < R.size(); ++k)
    out.expected_entropy[k] = expected_posterior_entropy(lambda, V, prior, (*ps)[2 * k].scores, (*ps)[2 * k + 1].scores);
  std::vector<double> neg(R.size());
  for (std::size_t k = 0; k < R.size(); ++k) neg[k] = -out.expected_entropy[k];
  out.region = argmax(neg, allowed);
  out.question = questions[out.region];
  return out;
}

}  // namespace

Result<QuestionChoice> choose_question(const DialogueOptions& o, double lambda, const Dialogue& d,
                                       const std::vector<Box>& R, const std::vector<double>& V,
                                       const std::vector<bool>& asked_before, std::mt19937_64& rng,
                                       bool backend_resolves_refs, const ModuleTrip& trip) {
  std::vector<bool> fresh(R.size());
  for (std::size_t i = 0; i < R.size(); ++i) fresh[i] = !asked_before[i];
  const bool any_fresh = std::find(fresh.begin(), fresh.end(), true) != fresh.end();
  const std::vector<bool>* allowed = any_fresh ? &fresh : nullptr;
  if (o.strategy == Strategy::kInfogain) return choose_by_infogain(o, lambda, d, R, V, allowed, backend_resolves_refs, trip);
  QuestionChoice out;
  out.region = o.strategy == Strategy::kRandom ? static_cast<int>(rng() % R.size()) : argmax(V, allowed);
  auto q = trip({ask_call(d, {R[out.region]})});
  if (!q) return q.error();
  out.question = (*q)[0].questions[0];
  return out;
}

}  // namespace imdial::runtime
