#include "imdial/eval/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "imdial/formats/hash.h"

namespace imdial::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

double log_binomial_pmf(std::int64_t n, std::int64_t k, double p) {
  return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) +
         (n - k) * std::log1p(-p);
}

Interval percentile_interval(std::vector<double>& values, double level) {
  std::sort(values.begin(), values.end());
  const double a = (1 - level) / 2;
  return {quantile_sorted(values, a), quantile_sorted(values, 1 - a)};
}

}  // namespace

Interval wilson_interval(std::int64_t k, std::int64_t n, double z) {
  if (n <= 0) return {kNaN, kNaN};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denom = 1 + z2 / nn;
  const double centre = (p + z2 / (2 * nn)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double mcnemar_exact_p(std::int64_t b, std::int64_t c) {
  const std::int64_t n = b + c;
  if (n == 0) return 1;
  const std::int64_t k = std::min(b, c);
  if (2 * k == n) return 1;
  // 2 * P(X <= k), X ~ Binomial(n, 1/2). Up to n = 1000 the terms C(n, i) / 2^n are built up
  // from 2^-n by exact-ish products (exact for small n); beyond that in log space, from the
  // largest term down.
  double sum = 0;
  if (n <= 1000) {
    double term = std::ldexp(1.0, static_cast<int>(-n));
    for (std::int64_t i = 0; i <= k; ++i) {
      sum += term;
      term = term * static_cast<double>(n - i) / static_cast<double>(i + 1);
    }
  } else {
    double log_term = std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + n * std::log(0.5);
    for (std::int64_t i = k; i >= 0; --i) {
      const double t = std::exp(log_term);
      sum += t;
      if (t < sum * 1e-17) break;
      log_term += std::log(static_cast<double>(i)) - std::log(static_cast<double>(n - i + 1));
    }
  }
  return std::min(1.0, 2 * sum);
}

Rng::Rng(std::uint64_t seed) {
  for (auto& s : s_) s = splitmix64(seed);
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

std::int64_t Rng::binomial(std::int64_t n, double p) {
  if (n <= 0 || p <= 0) return 0;
  if (p >= 1) return n;
  if (p > 0.5) return n - binomial(n, 1 - p);
  const double q = 1 - p;
  double u = uniform();
  if (n * p < 30) {
    // Inversion from 0: P(0) = q^n, P(k+1) = P(k) * (n-k)/(k+1) * p/q.
    double f = std::exp(n * std::log1p(-p));
    const double s = p / q;
    for (std::int64_t k = 0; k <= n; ++k) {
      if (u < f) return k;
      u -= f;
      f *= static_cast<double>(n - k) / static_cast<double>(k + 1) * s;
      if (f <= 0) return k;  // rounding left a sliver of mass beyond the support's tail
    }
    return n;
  }
  // Inversion from the mode outwards (both tails alternately): the enumeration order does not
  // change the distribution, and the expected number of steps is about 1.6 standard deviations.
  const std::int64_t m = std::min<std::int64_t>(n, static_cast<std::int64_t>((n + 1) * p));
  const double fm = std::exp(log_binomial_pmf(n, m, p));
  u -= fm;
  if (u < 0) return m;
  std::int64_t lo = m, hi = m;
  double flo = fm, fhi = fm;
  const double ratio_down = q / p, ratio_up = p / q;
  while (lo > 0 || hi < n) {
    if (lo > 0) {
      flo *= static_cast<double>(lo) / static_cast<double>(n - lo + 1) * ratio_down;
      --lo;
      u -= flo;
      if (u < 0) return lo;
    }
    if (hi < n) {
      fhi *= static_cast<double>(n - hi) / static_cast<double>(hi + 1) * ratio_up;
      ++hi;
      u -= fhi;
      if (u < 0) return hi;
    }
    if (flo < fm * 1e-18 && fhi < fm * 1e-18) break;  // the rest is rounding error
  }
  return m;
}

void Rng::multinomial(std::int64_t n, std::span<const std::int64_t> counts, std::span<std::int64_t> out) {
  std::int64_t total = std::accumulate(counts.begin(), counts.end(), std::int64_t{0});
  std::int64_t left = n;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (left == 0 || total <= 0) {
      out[i] = 0;
      continue;
    }
    if (i + 1 == counts.size() || counts[i] == total) {
      out[i] = left;
    } else {
      out[i] = binomial(left, static_cast<double>(counts[i]) / static_cast<double>(total));
    }
    left -= out[i];
    total -= counts[i];
  }
}

std::uint64_t stream_seed(std::uint64_t seed, std::string_view name) {
  std::uint64_t x = seed ^ fnv1a_64(name);
  return splitmix64(x);
}

double quantile_sorted(std::span<const double> sorted, double p) {
  if (sorted.empty()) return kNaN;
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  if (i + 1 >= sorted.size()) return sorted.back();
  const double frac = pos - static_cast<double>(i);
  return sorted[i] + (sorted[i + 1] - sorted[i]) * frac;
}

BootstrapResult bootstrap_proportion(std::int64_t k, std::int64_t n, int resamples, std::uint64_t seed,
                                     double level) {
  BootstrapResult out;
  if (n <= 0 || resamples <= 0) {
    out.interval = {kNaN, kNaN};
    return out;
  }
  Rng rng(seed);
  std::vector<double> v(static_cast<std::size_t>(resamples));
  const double p = static_cast<double>(k) / static_cast<double>(n);
  for (double& x : v) x = static_cast<double>(rng.binomial(n, p)) / static_cast<double>(n);
  out.interval = percentile_interval(v, level);
  return out;
}

BootstrapResult bootstrap_mean(std::span<const double> values, std::span<const std::int64_t> counts,
                               int resamples, std::uint64_t seed, double level) {
  BootstrapResult out;
  const std::int64_t n = std::accumulate(counts.begin(), counts.end(), std::int64_t{0});
  if (n <= 0 || resamples <= 0) {
    out.interval = {kNaN, kNaN};
    return out;
  }
  Rng rng(seed);
  std::vector<double> v(static_cast<std::size_t>(resamples));
  std::vector<std::int64_t> draw(counts.size());
  for (double& x : v) {
    rng.multinomial(n, counts, draw);
    double sum = 0;
    for (std::size_t i = 0; i < draw.size(); ++i) sum += values[i] * static_cast<double>(draw[i]);
    x = sum / static_cast<double>(n);
  }
  out.interval = percentile_interval(v, level);
  return out;
}

BootstrapResult paired_bootstrap(std::int64_t b, std::int64_t c, std::int64_t n, int resamples,
                                 std::uint64_t seed, double level) {
  BootstrapResult out;
  if (n <= 0 || resamples <= 0) {
    out.interval = {kNaN, kNaN};
    out.p_value = kNaN;
    return out;
  }
  Rng rng(seed);
  const std::int64_t counts[3] = {b, c, n - b - c};
  std::int64_t draw[3];
  const double d = static_cast<double>(b - c) / static_cast<double>(n);
  std::vector<double> v(static_cast<std::size_t>(resamples));
  std::int64_t extreme = 0;
  for (double& x : v) {
    rng.multinomial(n, counts, draw);
    x = static_cast<double>(draw[0] - draw[1]) / static_cast<double>(n);
    // |d* - d| >= |d| with a tolerance: both sides are multiples of 1/n.
    if (std::abs(x - d) >= std::abs(d) - 1e-12) ++extreme;
  }
  out.p_value = static_cast<double>(extreme) / static_cast<double>(resamples);
  out.interval = percentile_interval(v, level);
  return out;
}

}  // namespace imdial::eval
