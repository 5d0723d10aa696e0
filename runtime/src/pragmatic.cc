#include "imdial/runtime/pragmatic.h"

#include <algorithm>
#include <cmath>

namespace imdial::runtime {
namespace {

// w * x, with 0 * -inf = 0: a module whose weight is zero cannot veto a candidate.
double weighted(double w, double x) { return w == 0 ? 0 : w * x; }

}  // namespace

std::vector<double> softmax(std::span<const double> s) {
  std::vector<double> p(s.size(), s.empty() ? 0 : 1.0 / static_cast<double>(s.size()));
  if (s.empty()) return p;
  const double mx = *std::max_element(s.begin(), s.end());
  if (!std::isfinite(mx)) return p;
  double z = 0;
  for (std::size_t i = 0; i < s.size(); ++i) z += (p[i] = std::exp(s[i] - mx));
  for (double& x : p) x /= z;
  return p;
}

double entropy(std::span<const double> p) {
  double h = 0;
  for (double x : p)
    if (x > 0) h -= x * std::log(x);
  return h;
}

int argmax(std::span<const double> s, const std::vector<bool>* allowed) {
  int best = -1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (allowed && !(*allowed)[i]) continue;
    if (best < 0 || s[i] > s[best]) best = static_cast<int>(i);
  }
  return best;
}

PragmaticPosterior pragmatic_posterior(double lambda, std::span<const double> aint, std::span<const double> vg) {
  PragmaticPosterior out;
  out.scores.resize(vg.size());
  for (std::size_t i = 0; i < vg.size(); ++i) out.scores[i] = weighted(lambda, aint[i]) + weighted(1 - lambda, vg[i]);
  out.posterior = softmax(out.scores);
  out.best = argmax(out.scores);
  return out;
}

}  // namespace imdial::runtime
