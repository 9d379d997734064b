// Generalised least squares on plain linear regressions with known truth.
#include "aerotune/ident/gls.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/ident/noise.hpp"

namespace aerotune {
namespace {

struct Problem {
  Eigen::MatrixXd x;
  Eigen::VectorXd beta;
  Eigen::VectorXd y;
};

// y = X beta + v, X with white N(0,1) columns, v AR(1) with pole `pole`
// (v(k) = pole v(k-1) + e(k)) and stationary std `std`.
Problem make_problem(int m, int n, double pole, double std, std::uint64_t seed) {
  GaussianNoise g(seed);
  Problem p;
  p.x.resize(m, n);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < m; ++k) p.x(k, j) = g.next();
  p.beta = Eigen::VectorXd::LinSpaced(n, 1.0, -1.0);
  Ar1Disturbance v(std, pole, seed + 99);
  p.y = p.x * p.beta;
  for (int k = 0; k < m; ++k) p.y(k) += v.next();
  return p;
}

TEST(Gls, FitArRecoversKnownCoefficients) {
  // e(k) = 1.5 e(k-1) - 0.7 e(k-2) + w(k): D(z) = 1 - 1.5 z^-1 + 0.7 z^-2.
  GaussianNoise g(5);
  const int m = 20000;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(m);
  for (int k = 2; k < m; ++k) e(k) = 1.5 * e(k - 1) - 0.7 * e(k - 2) + g.next();
  double rss = 0.0;
  const Eigen::VectorXd ar = fit_ar(e, 2, 2, &rss);
  EXPECT_DOUBLE_EQ(ar(0), 1.0);
  EXPECT_NEAR(ar(1), -1.5, 0.02);
  EXPECT_NEAR(ar(2), 0.7, 0.02);
  EXPECT_NEAR(rss / (m - 2), 1.0, 0.05);  // innovation variance
}

TEST(Gls, FilterRowsByArMatchesDifferenceEquation) {
  Eigen::MatrixXd x(6, 2);
  x << 1, 2, 3, 5, 8, 13, 21, 34, 55, 89, 144, 233;
  Eigen::VectorXd ar(3);
  ar << 1.0, -0.5, 0.25;
  const Eigen::MatrixXd f = filter_rows_by_ar(x, ar);
  ASSERT_EQ(f.rows(), 4);
  for (int k = 2; k < 6; ++k)
    for (int j = 0; j < 2; ++j)
      EXPECT_DOUBLE_EQ(f(k - 2, j), x(k, j) - 0.5 * x(k - 1, j) + 0.25 * x(k - 2, j));
}

TEST(Gls, OlsCovarianceEqualsNormalEquations) {
  const Problem p = make_problem(400, 5, 0.0, 0.1, 11);
  GlsOptions o;
  o.ar_order = 0;
  const GlsResult r = solve_gls(p.x, p.y, o);
  EXPECT_EQ(r.summary.termination, GlsTermination::kWhiteNoise);
  // Second path: normal equations.
  const Eigen::MatrixXd xtx = p.x.transpose() * p.x;
  const Eigen::VectorXd beta = xtx.ldlt().solve(p.x.transpose() * p.y);
  const double s2 = (p.y - p.x * beta).squaredNorm() / (400 - 5);
  EXPECT_LT((r.theta - beta).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((r.covariance - s2 * xtx.inverse()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(r.sigma * r.sigma, s2, 1e-14);
}

TEST(Gls, ArNoiseIsModelledAndTheFitIsBetterThanOls) {
  // Strongly coloured noise (pole 0.95). Over 10 seeds, GLS errors are
  // smaller than OLS errors and its +-2 sigma intervals cover the truth
  // (OLS's covariance formula, which assumes white noise, does not).
  double gls_sq = 0.0, ols_sq = 0.0;
  int gls_in = 0, ols_in = 0, total = 0, order_one = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Problem p = make_problem(1000, 4, 0.95, 1.0, seed);
    // Low-frequency regressors (a cumulative sum) so the colour matters.
    for (int j = 0; j < 4; ++j) {
      for (int k = 1; k < 1000; ++k) p.x(k, j) = 0.9 * p.x(k - 1, j) + p.x(k, j);
    }
    p.y = p.x * p.beta + (p.y - make_problem(1000, 4, 0.0, 0.0, seed).x * p.beta);
    const GlsResult r = solve_gls(p.x, p.y);
    order_one += r.summary.ar_order == 1;
    EXPECT_TRUE(r.summary.termination == GlsTermination::kConverged) << r.summary.message;
    for (int j = 0; j < 4; ++j) {
      gls_sq += std::pow(r.theta(j) - p.beta(j), 2);
      ols_sq += std::pow(r.ols_theta(j) - p.beta(j), 2);
      gls_in += std::abs(r.theta(j) - p.beta(j)) <= 2 * std::sqrt(r.covariance(j, j));
      ols_in += std::abs(r.ols_theta(j) - p.beta(j)) <= 2 * std::sqrt(r.ols_covariance(j, j));
      ++total;
    }
    EXPECT_NEAR(r.ar(1), -0.95, 0.05) << "seed " << seed;
  }
  const double gls_rms = std::sqrt(gls_sq / total), ols_rms = std::sqrt(ols_sq / total);
  const std::string figures =
      fmt::format("GLS rms {:.4f} covered {}/{}; OLS rms {:.4f} covered {}/{}; BIC chose order 1 "
                  "in {}/10", gls_rms, gls_in, total, ols_rms, ols_in, total, order_one);
  EXPECT_LT(gls_rms, 0.7 * ols_rms) << figures;
  EXPECT_GE(gls_in, 0.85 * total) << figures;
  EXPECT_LT(ols_in, gls_in) << figures;
  EXPECT_GE(order_one, 8) << figures;
}

TEST(Gls, NoiseFreeDataEndsAsExactFit) {
  Problem p = make_problem(100, 3, 0.0, 0.0, 2);
  const GlsResult r = solve_gls(p.x, p.y);
  EXPECT_EQ(r.summary.termination, GlsTermination::kExactFit) << r.summary.message;
  EXPECT_LT((r.theta - p.beta).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Gls, WhiteNoiseChoosesOrderZero) {
  const Problem p = make_problem(2000, 3, 0.0, 0.5, 4);
  const GlsResult r = solve_gls(p.x, p.y);
  EXPECT_EQ(r.summary.ar_order, 0) << r.summary.message;
  EXPECT_EQ(r.summary.termination, GlsTermination::kWhiteNoise);
  EXPECT_EQ(r.summary.criterion_values.size(), 11u);
  EXPECT_EQ(r.theta, r.ols_theta);
}

TEST(Gls, IterationCapIsReported) {
  const Problem p = make_problem(500, 3, 0.9, 1.0, 8);
  GlsOptions o;
  o.ar_order = 2;
  o.max_iterations = 1;
  const GlsResult r = solve_gls(p.x, p.y, o);
  EXPECT_EQ(r.summary.termination, GlsTermination::kMaxIterations) << r.summary.message;
  EXPECT_EQ(r.summary.iterations, 1);
  EXPECT_EQ(r.summary.ar_order, 2);
  EXPECT_EQ(r.samples_used, 498);
  EXPECT_STREQ(to_string(r.summary.termination), "max_iterations");
}

TEST(Gls, RankDeficientRegressorsAreANumericalError) {
  Problem p = make_problem(100, 3, 0.0, 0.1, 1);
  p.x.col(2) = 2.0 * p.x.col(0);
  EXPECT_THROW(solve_gls(p.x, p.y), NumericalError);
}

TEST(Gls, OptionsNameTheViolatedConstraint) {
  GlsOptions o;
  o.max_iterations = 0;
  try {
    o.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gls.max_iterations"), std::string::npos);
  }
  o = GlsOptions{};
  o.ar_order = -2;
  EXPECT_THROW(o.validate(), InputError);
  o = GlsOptions{};
  o.parameter_tolerance = 0.0;
  EXPECT_THROW(o.validate(), InputError);
  const Problem p = make_problem(10, 3, 0.0, 0.1, 1);
  EXPECT_THROW(solve_gls(p.x, p.y.head(9)), InputError);
}

}  // namespace
}  // namespace aerotune
