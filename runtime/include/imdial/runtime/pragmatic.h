// The pragmatic inference step of PROGrasp's Algorithm 1, and the small probability helpers the
// runtime's question strategies share. After the answer a_t to question q_t, every candidate r
// in R gets the mixed score
//   s(r) = lambda * log P_A(a_t | r, q_t) + (1 - lambda) * log P_V(r | D_<=t)
// (lambda: the rationality; 0 is LiteralGrasp, 1 trusts the answer interpreter alone); the
// posterior over R is softmax(s) and the choice r_hat is argmax s.
#pragma once

#include <span>
#include <vector>

namespace imdial::runtime {

struct PragmaticPosterior {
  std::vector<double> scores;     // s(r) per candidate
  std::vector<double> posterior;  // softmax(s)
  int best = -1;                  // argmax s, the first on ties; -1 when there are no candidates
};

// `aint` and `vg` are per-candidate natural-log scores of the same length (-inf allowed: a module
// that gives a box no chance; a weight of 0 cannot veto, so 0 * -inf counts as 0).
PragmaticPosterior pragmatic_posterior(double lambda, std::span<const double> aint, std::span<const double> vg);

// exp(s - max) normalised; uniform when no score is finite; empty for empty s.
std::vector<double> softmax(std::span<const double> s);
// Shannon entropy in nats of a distribution.
double entropy(std::span<const double> p);
// The index of the largest score among those `allowed` (all when null), the first on ties; -1
// when there is none.
int argmax(std::span<const double> s, const std::vector<bool>* allowed = nullptr);

}  // namespace imdial::runtime
