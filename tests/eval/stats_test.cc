// Intervals and tests against known values (scipy.stats.binomtest for McNemar, the closed form
// for Wilson), and the exactness and determinism of the bootstrap's sampler.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "imdial/eval/stats.h"

namespace imdial::eval {
namespace {

TEST(Wilson, KnownValues) {
  // At n = 100 a 90% accuracy has an interval about 12 points wide.
  Interval i = wilson_interval(90, 100);
  EXPECT_NEAR(i.low, 0.8256343384950865, 1e-12);
  EXPECT_NEAR(i.high, 0.9447708629393249, 1e-12);
  EXPECT_NEAR(i.high - i.low, 0.119, 0.001);
  i = wilson_interval(87, 100);
  EXPECT_NEAR(i.low, 0.7901964855992357, 1e-12);
  EXPECT_NEAR(i.high, 0.9224283257275948, 1e-12);
  i = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(i.low, 0.0);
  EXPECT_NEAR(i.high, 0.2775327998628892, 1e-12);
  i = wilson_interval(10, 10);
  EXPECT_NEAR(i.low, 0.7224672001371107, 1e-12);
  EXPECT_LE(i.high, 1.0);
  EXPECT_TRUE(std::isnan(wilson_interval(0, 0).low));
}

TEST(McNemar, MatchesScipyBinomtest) {
  // scipy.stats.binomtest(b, b + c).pvalue
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(1, 6), 0.125);
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(6, 1), 0.125);
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(0, 5), 0.0625);
  EXPECT_NEAR(mcnemar_exact_p(10, 25), 0.016673847800120715, 1e-13);
  EXPECT_NEAR(mcnemar_exact_p(12, 2), 0.012939453125, 1e-14);
  EXPECT_NEAR(mcnemar_exact_p(480, 520), 0.2174482932041409, 1e-11);
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(3, 3), 1.0);
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(0, 0), 1.0);
  EXPECT_GE(mcnemar_exact_p(0, 2000), 0.0);  // 2^-1999 underflows to 0; no NaN
  EXPECT_NEAR(mcnemar_exact_p(900, 1100), 8.457089535503812e-06, 1e-15);  // the log-space branch (n > 1000)
  EXPECT_FALSE(std::isnan(mcnemar_exact_p(100000, 100500)));
}

TEST(Rng, DeterministicAndSeedSensitive) {
  Rng a(7), b(7), c(8);
  std::vector<std::uint64_t> va, vb, vc;
  for (int i = 0; i < 5; ++i) va.push_back(a.next()), vb.push_back(b.next()), vc.push_back(c.next());
  EXPECT_EQ(va, vb);
  EXPECT_NE(va, vc);
  EXPECT_NE(stream_seed(7, "m|val|acc|0.5"), stream_seed(7, "m|val|acc|0.9"));
  EXPECT_EQ(stream_seed(7, "x"), stream_seed(7, "x"));
  // Computed by the hash before it moved onto formats' fnv1a_64: bootstrap intervals depend on them.
  EXPECT_EQ(stream_seed(7, "prograsp|val|acc|0.5"), 0x19e3a9034e53eeeeULL);
  EXPECT_EQ(stream_seed(0, ""), 0xc3817c016ba4ff30ULL);
  EXPECT_EQ(stream_seed(7, "x"), 0xbdc542ea21c8f8bfULL);
}

// Chi-square goodness of fit of many draws against the exact pmf (fixed seed: not flaky).
double chi_square(std::int64_t n, double p, int draws, std::uint64_t seed, int* dof) {
  Rng rng(seed);
  std::vector<double> observed(static_cast<std::size_t>(n + 1), 0);
  for (int i = 0; i < draws; ++i) observed[static_cast<std::size_t>(rng.binomial(n, p))] += 1;
  double chi = 0;
  *dof = -1;
  double pooled_o = 0, pooled_e = 0;
  for (std::int64_t k = 0; k <= n; ++k) {
    const double logpmf = std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) +
                          (n - k) * std::log1p(-p);
    pooled_e += draws * std::exp(logpmf);
    pooled_o += observed[static_cast<std::size_t>(k)];
    if (pooled_e >= 20) {
      chi += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
      pooled_o = pooled_e = 0;
      ++*dof;
    }
  }
  return chi;
}

TEST(Rng, BinomialMatchesThePmf) {
  // Small n*p (inversion from 0), large n*p (from the mode), p > 1/2 (mirrored).
  for (auto [n, p] : {std::pair<std::int64_t, double>{50, 0.1}, {1000, 0.4}, {100000, 0.87}, {20, 0.5}}) {
    int dof = 0;
    const double chi = chi_square(n, p, 200000, 11, &dof);
    // The 99.9% quantile of chi-square is below dof + 5 sqrt(2 dof) + 10 for these dof.
    EXPECT_LT(chi, dof + 5 * std::sqrt(2.0 * dof) + 10) << "n=" << n << " p=" << p << " dof=" << dof;
  }
  Rng rng(3);
  EXPECT_EQ(rng.binomial(0, 0.5), 0);
  EXPECT_EQ(rng.binomial(10, 0.0), 0);
  EXPECT_EQ(rng.binomial(10, 1.0), 10);
}

TEST(Rng, MultinomialSumsToN) {
  Rng rng(5);
  const std::vector<std::int64_t> counts = {10, 0, 30, 60};
  std::vector<std::int64_t> out(4);
  double mean0 = 0;
  for (int i = 0; i < 2000; ++i) {
    rng.multinomial(100, counts, out);
    EXPECT_EQ(std::accumulate(out.begin(), out.end(), std::int64_t{0}), 100);
    EXPECT_EQ(out[1], 0);
    mean0 += static_cast<double>(out[0]) / 2000;
  }
  EXPECT_NEAR(mean0, 10.0, 0.3);
}

TEST(Bootstrap, ProportionAgreesWithIndexResampling) {
  // The count shortcut and the textbook resampling of indices give the same interval (up to
  // Monte-Carlo noise) for 90 hits out of 100.
  const int B = 4000;
  BootstrapResult fast = bootstrap_proportion(90, 100, B, 1);
  Rng rng(2);
  std::vector<double> v;
  for (int b = 0; b < B; ++b) {
    int hits = 0;
    for (int i = 0; i < 100; ++i) hits += (rng.next() % 100) < 90;
    v.push_back(hits / 100.0);
  }
  std::sort(v.begin(), v.end());
  EXPECT_NEAR(fast.interval.low, quantile_sorted(v, 0.025), 0.011);
  EXPECT_NEAR(fast.interval.high, quantile_sorted(v, 0.975), 0.011);
  EXPECT_NEAR(fast.interval.low, 0.84, 0.011);
  EXPECT_NEAR(fast.interval.high, 0.95, 0.011);
  // Same seed, same interval.
  BootstrapResult again = bootstrap_proportion(90, 100, B, 1);
  EXPECT_EQ(fast.interval.low, again.interval.low);
  EXPECT_EQ(fast.interval.high, again.interval.high);
}

TEST(Bootstrap, MeanOfInteractions) {
  const double values[] = {1, 2, 3};
  const std::int64_t counts[] = {50, 30, 20};  // mean 1.7
  BootstrapResult r = bootstrap_mean(values, counts, 2000, 9);
  EXPECT_LT(r.interval.low, 1.7);
  EXPECT_GT(r.interval.high, 1.7);
  EXPECT_NEAR(r.interval.high - r.interval.low, 2 * 1.96 * std::sqrt(0.61 / 100), 0.03);  // var = 3.5 - 1.7^2
}

TEST(Bootstrap, PairedDifference) {
  BootstrapResult same = paired_bootstrap(5, 5, 100, 2000, 3);
  EXPECT_GT(same.p_value, 0.9);
  EXPECT_LT(same.interval.low, 0.0);
  EXPECT_GT(same.interval.high, 0.0);
  BootstrapResult strong = paired_bootstrap(30, 5, 100, 2000, 3);
  EXPECT_LT(strong.p_value, 0.01);
  EXPECT_GT(strong.interval.low, 0.0);
  EXPECT_NEAR(mcnemar_exact_p(30, 5), 2.3e-5, 1e-5);  // both tests agree that this is no accident
}

TEST(Quantile, NumpyLinearInterpolation) {
  const std::vector<double> v = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.025), 1.075);
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 1.0), 4.0);
}

}  // namespace
}  // namespace imdial::eval
