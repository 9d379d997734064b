// The exact H-infinity norm against closed forms (a second-order
// resonance, a first-order lag peaking at 0 Hz, a static gain), against a
// dense independent scan of a MIMO system, and on a discrete resonance so
// sharp that a 400-point grid misses it by far.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/lti/frequency_grid.hpp"
#include "aerotune/lti/hinf_norm.hpp"
#include "aerotune/lti/transfer_function.hpp"

namespace aerotune {
namespace {

// w^2/(s^2 + 2 zeta w s + w^2): peak 1/(2 zeta sqrt(1 - zeta^2)) at w sqrt(1 - 2 zeta^2).
StateSpace resonance(double w, double zeta) { return transfer_function({w * w}, {1.0, 2.0 * zeta * w, w * w}); }
double resonance_peak(double zeta) { return 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta)); }

double sigma_max(const Eigen::MatrixXcd& g) { return Eigen::JacobiSVD<Eigen::MatrixXcd>(g).singularValues()(0); }

TEST(TransferFunction, RealisesItsRationalFunction) {
  const StateSpace g = transfer_function({2.0, 3.0, 1.0}, {4.0, 2.0, 8.0, 1.0});
  const FrequencyResponseEvaluator eval(g);
  for (double w : {0.0, 0.3, 2.0, 40.0}) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> want = (2.0 * s * s + 3.0 * s + 1.0) / (4.0 * s * s * s + 2.0 * s * s + 8.0 * s + 1.0);
    EXPECT_LE(std::abs(eval.at_rad_s(w)(0, 0) - want), 1e-14 * std::max(1.0, std::abs(want)));
  }
  EXPECT_THROW(transfer_function({1.0, 0.0}, {1.0}), InputError);
}

TEST(HinfNorm, SecondOrderResonanceIsItsClosedForm) {
  for (double zeta : {0.3, 0.05, 0.001}) {
    const HinfNorm n = hinf_norm(resonance(10.0, zeta));
    EXPECT_TRUE(n.converged);
    EXPECT_NEAR(n.value / resonance_peak(zeta), 1.0, 1e-9) << zeta;
    EXPECT_NEAR(n.frequency_rad_s / (10.0 * std::sqrt(1.0 - 2.0 * zeta * zeta)), 1.0, 1e-3) << zeta;
  }
}

TEST(HinfNorm, FirstOrderPeaksAtZeroAndAGainIsItsLargestSingularValue) {
  const HinfNorm lag = hinf_norm(transfer_function({3.0}, {1.0, 0.5}));
  EXPECT_NEAR(lag.value, 6.0, 1e-12);
  EXPECT_EQ(lag.frequency_rad_s, 0.0);
  Eigen::MatrixXd d(2, 2);
  d << 1.0, 2.0, 0.5, -1.0;
  const HinfNorm gain = hinf_norm(StateSpace::gain(d));
  EXPECT_NEAR(gain.value, Eigen::JacobiSVD<Eigen::MatrixXd>(d).singularValues()(0), 1e-14);
}

// Tustin maps the imaginary axis onto the unit circle: the discrete norm is
// the continuous one, at a peak a 400-point log grid misses.
TEST(HinfNorm, DiscreteTustinResonanceBetweenGridPointsIsFoundExactly) {
  const double ts = 0.004, zeta = 0.0005, w = kTwoPi * 7.3;
  DiscretizationOptions o;
  o.method = DiscretizationMethod::kTustin;
  const StateSpace d = discretize(resonance(w, zeta), ts, o);
  FrequencyGridOptions grid;
  grid.from_hz = 0.01;
  grid.points = 400;
  const FrequencyResponseEvaluator eval(d);
  double grid_max = 0.0;
  for (double wk : frequency_grid_rad_s(grid, ts)) grid_max = std::max(grid_max, std::abs(eval.at_rad_s(wk)(0, 0)));
  const HinfNorm n = hinf_norm(d);
  EXPECT_NEAR(n.value / resonance_peak(zeta), 1.0, 1e-8);
  EXPECT_LT(grid_max, 0.5 * n.value);  // the grid alone reports less than half the peak
  // With the grid as the start, the same answer.
  EXPECT_NEAR(hinf_norm(d, frequency_grid_rad_s(grid, ts)).value / n.value, 1.0, 1e-10);
}

TEST(HinfNorm, MimoMatchesADenseIndependentScan) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd a(6, 6), b(6, 3), c(2, 6), d(2, 3);
  for (int i = 0; i < 6; ++i) for (int j = 0; j < 6; ++j) a(i, j) = 0.4 * nd(rng);
  for (int i = 0; i < 6; ++i) for (int j = 0; j < 3; ++j) b(i, j) = nd(rng);
  for (int i = 0; i < 2; ++i) for (int j = 0; j < 6; ++j) c(i, j) = nd(rng);
  for (int i = 0; i < 2; ++i) for (int j = 0; j < 3; ++j) d(i, j) = 0.1 * nd(rng);
  // Stable discrete A: scale its spectral radius to 0.97.
  const double rho = a.eigenvalues().cwiseAbs().maxCoeff();
  a *= 0.97 / rho;
  const double ts = 0.01;
  const StateSpace sys(a, b, c, d, ts);
  const FrequencyResponseEvaluator eval(sys);
  // Dense scan of theta in [0, pi], then golden-section refinement of the best cell.
  const int points = 200000;
  double best = 0.0, best_w = 0.0;
  for (int k = 0; k <= points; ++k) {
    const double w = kPi / ts * k / points;
    const double s = sigma_max(eval.at_rad_s(w));
    if (s > best) { best = s; best_w = w; }
  }
  double lo = std::max(0.0, best_w - kPi / ts / points), hi = std::min(kPi / ts, best_w + kPi / ts / points);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 100; ++it) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (sigma_max(eval.at_rad_s(x1)) > sigma_max(eval.at_rad_s(x2))) hi = x2; else lo = x1;
  }
  const double scan = std::max(best, sigma_max(eval.at_rad_s(0.5 * (lo + hi))));
  const HinfNorm n = hinf_norm(sys);
  EXPECT_TRUE(n.converged);
  EXPECT_NEAR(n.value / scan, 1.0, 1e-9);
}

}  // namespace
}  // namespace aerotune
