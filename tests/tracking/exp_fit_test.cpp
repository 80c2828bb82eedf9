// The α(y_h) = k1·e^(−k2·y_h) + α_asym fit: recovers known parameters with honest standard
// errors, and refuses (no α_asym) when the data cannot determine the asymptote.
#include <cmath>
#include <random>

#include "tests/support/test_support.hpp"
#include "tracking/exp_fit.hpp"

namespace {

using gd::tracking::fit_splitting_angle;
using gd::tracking::FitSettings;

struct Data {
  std::vector<double> y, a;
};

Data law(double k1, double k2, double asym, double y_max, int n, double noise, unsigned seed) {
  Data d;
  std::mt19937 rng(seed);
  std::normal_distribution<double> e(0.0, noise);
  for (int i = 0; i < n; ++i) {
    const double y = y_max * i / (n - 1);
    d.y.push_back(y);
    d.a.push_back(k1 * std::exp(-k2 * y) + asym + (noise > 0 ? e(rng) : 0.0));
  }
  return d;
}

TEST(ExpFit, RecoversExactParameters) {
  const Data d = law(120.0, 0.05, 60.0, 100.0, 80, 0.0, 1);
  const auto f = fit_splitting_angle(d.y, d.a, FitSettings{});
  ASSERT_TRUE(f.converged) << f.status;
  EXPECT_NEAR(f.alpha_asym_deg, 60.0, 1e-6);
  EXPECT_NEAR(f.k1_deg, 120.0, 1e-6);
  EXPECT_NEAR(f.k2_per_mm, 0.05, 1e-9);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
  EXPECT_EQ(f.points, 80);
  EXPECT_DOUBLE_EQ(f.y_min_mm, 0.0);
  EXPECT_DOUBLE_EQ(f.y_max_mm, 100.0);
}

TEST(ExpFit, StandardErrorsCoverTheTruth) {
  // Over many noisy repetitions the truth lies within 2 standard errors about 95 % of the time.
  int inside = 0, n = 0;
  double mean_se = 0.0, sd = 0.0, mean = 0.0;
  std::vector<double> est;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const Data d = law(110.0, 0.04, 70.0, 120.0, 60, 2.0, seed);
    const auto f = fit_splitting_angle(d.y, d.a, FitSettings{});
    ASSERT_TRUE(f.converged) << f.status;
    inside += std::abs(f.alpha_asym_deg - 70.0) <= 2.0 * f.alpha_asym_se;
    mean_se += f.alpha_asym_se;
    est.push_back(f.alpha_asym_deg);
    ++n;
  }
  for (double v : est) mean += v / n;
  for (double v : est) sd += (v - mean) * (v - mean) / (n - 1);
  sd = std::sqrt(sd);
  mean_se /= n;
  EXPECT_NEAR(static_cast<double>(inside) / n, 0.95, 0.05);
  EXPECT_NEAR(mean_se, sd, 0.25 * sd) << "the standard error matches the scatter";
  EXPECT_NEAR(mean, 70.0, 3.0 * sd / std::sqrt(n));
}

TEST(ExpFit, NoAsymptoteWithoutEnoughDecay) {
  // 10 mm of a 20 mm decay length: α is still falling steeply, the asymptote is a guess.
  const Data d = law(120.0, 0.05, 60.0, 10.0, 40, 0.3, 2);
  const auto f = fit_splitting_angle(d.y, d.a, FitSettings{});
  EXPECT_FALSE(f.converged);
  EXPECT_TRUE(std::isnan(f.alpha_asym_deg));
  EXPECT_NE(f.status.find("asymptote not reached"), std::string::npos) << f.status;
}

TEST(ExpFit, RefusesDataWithoutDecay) {
  // A constant angle: k1 and k2 are not determined.
  Data d;
  std::mt19937 rng(3);
  std::normal_distribution<double> e(0.0, 0.5);
  for (int i = 0; i < 50; ++i) {
    d.y.push_back(i);
    d.a.push_back(70.0 + e(rng));
  }
  const auto f = fit_splitting_angle(d.y, d.a, FitSettings{});
  EXPECT_FALSE(f.converged) << f.alpha_asym_deg << " k1 " << f.k1_deg << " +- " << f.k1_se << " k2 "
                            << f.k2_per_mm << " " << f.status;
  EXPECT_TRUE(std::isnan(f.alpha_asym_deg));
  // A rising angle is no decay either.
  const Data up = law(-60.0, 0.05, 120.0, 100.0, 50, 0.0, 4);
  const auto g = fit_splitting_angle(up.y, up.a, FitSettings{});
  EXPECT_FALSE(g.converged);
  EXPECT_TRUE(std::isnan(g.alpha_asym_deg));
}

TEST(ExpFit, TooFewPointsOrIterations) {
  const Data d = law(120.0, 0.05, 60.0, 100.0, 8, 0.0, 5);
  const auto f = fit_splitting_angle(d.y, d.a, FitSettings{});
  EXPECT_FALSE(f.converged);
  EXPECT_NE(f.status.find("only 8 usable points"), std::string::npos) << f.status;
  FitSettings s;
  s.max_iterations = 2;
  const Data e = law(120.0, 0.05, 60.0, 100.0, 50, 1.0, 6);
  const auto g = fit_splitting_angle(e.y, e.a, s);
  EXPECT_FALSE(g.converged);
  EXPECT_NE(g.status.find("did not converge"), std::string::npos) << g.status;
  EXPECT_TRUE(std::isnan(g.alpha_asym_deg));
}

TEST(ExpFit, FitsOnlyTheRequestedRangeAndFiniteValues) {
  Data d = law(120.0, 0.05, 60.0, 100.0, 101, 0.0, 7);
  d.a[50] = std::nan("");
  for (int i = 80; i <= 100; ++i) d.a[static_cast<std::size_t>(i)] += 30.0;  // a later event
  FitSettings s;
  s.y_max_mm = 79.5;
  const auto f = fit_splitting_angle(d.y, d.a, s);
  ASSERT_TRUE(f.converged) << f.status;
  EXPECT_EQ(f.points, 79);
  EXPECT_NEAR(f.alpha_asym_deg, 60.0, 1e-6);
  EXPECT_DOUBLE_EQ(f.y_max_mm, 79.0);
}

}  // namespace
