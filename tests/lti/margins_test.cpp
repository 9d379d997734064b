// Loop margins against closed forms, brute-force dense grids, and the
// octave-control fixture (tests/fixtures/margins/).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/margins.hpp"

namespace aerotune {
namespace {

using cd = std::complex<double>;
constexpr double kDeg = 180.0 / kPi;

std::vector<double> log_grid(double w0, double w1, int n) {
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = w0 * std::pow(w1 / w0, static_cast<double>(i) / (n - 1));
  return w;
}

cd polyval(const std::vector<double>& coefficients, cd x) {  // descending powers
  cd value = 0.0;
  for (double c : coefficients) value = value * x + c;
  return value;
}

// num/den in s (ts = 0) or z (ts > 0), times e^{-s delay} for continuous loops.
LoopTransfer transfer(std::vector<double> num, std::vector<double> den, double ts = 0.0,
                      double delay_s = 0.0) {
  return [num, den, ts, delay_s](double w) {
    const cd x = ts > 0.0 ? std::exp(cd(0.0, w * ts)) : cd(0.0, w);
    cd value = polyval(num, x) / polyval(den, x);
    if (delay_s > 0.0) value *= std::exp(cd(0.0, -w * delay_s));
    return value;
  };
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Largest real part of the roots of a polynomial (descending coefficients),
// from the eigenvalues of its companion matrix.
double max_real_root(const std::vector<double>& p) {
  const int n = static_cast<int>(p.size()) - 1;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) companion(0, j) = -p[j + 1] / p[0];
  for (int i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  return companion.eigenvalues().real().maxCoeff();
}

TEST(LoopMargins, IntegratorHasPhaseMarginNinetyAtItsGainAndNoGainMargin) {
  const double k = 2.5;
  const LoopMargins m = compute_loop_margins(transfer({k}, {1, 0}), log_grid(1e-3, 1e3, 300), 0.0);
  ASSERT_EQ(m.classical.gain_crossovers.size(), 1u);
  EXPECT_LT(rel(m.classical.phase_margin_rad_s, k), 1e-10);
  EXPECT_NEAR(m.classical.phase_margin_deg, 90.0, 1e-9);
  EXPECT_TRUE(m.classical.phase_crossovers.empty());
  EXPECT_EQ(m.classical.gain_margin_db, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(m.classical.gain_margin_rad_s));
  EXPECT_EQ(m.classical.gain_margin_up_db, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.classical.gain_margin_down_db, -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(m.classical.gain_margin_down_rad_s));
  // S - 1/2 = (s - k) / (2 (s + k)) is all-pass: alpha = 2, the disk
  // guarantees 90 deg and (to rounding) an unbounded gain margin.
  EXPECT_NEAR(m.disk.alpha, 2.0, 1e-12);
  EXPECT_NEAR(m.disk.phase_margin_deg, 90.0, 1e-9);
  EXPECT_GT(m.disk.gain_margin_db, 250.0);
}

TEST(LoopMargins, DelayedIntegratorHasEveryPhaseCrossover) {
  // L = k e^{-sT} / s: |L| = 1 at w = k, phase -90 - w T (rad -> deg).
  const double k = 1.0, delay = 0.5;
  const LoopMargins m =
      compute_loop_margins(transfer({k}, {1, 0}, 0.0, delay), log_grid(1e-2, 1e2, 2000), 0.0);
  EXPECT_LT(rel(m.classical.phase_margin_rad_s, k), 1e-10);
  EXPECT_NEAR(m.classical.phase_margin_deg, 90.0 - k * delay * kDeg, 1e-8);
  // Phase crossovers at w_n = (4n + 1) pi / (2T), |L| = k / w_n.
  const auto& crossovers = m.classical.phase_crossovers;
  ASSERT_EQ(crossovers.size(), 8u);  // (4n + 1) pi < 100 for n = 0..7
  for (int n = 0; n < 8; ++n) {
    const double w = (4 * n + 1) * kPi / (2 * delay);
    EXPECT_LT(rel(crossovers[n].frequency_rad_s, w), 1e-10) << n;
    EXPECT_NEAR(crossovers[n].gain_margin_db, 20.0 * std::log10(w / k), 1e-8) << n;
  }
  EXPECT_NEAR(m.classical.gain_margin_db, 20.0 * std::log10(kPi / (2 * k * delay)), 1e-8);
  EXPECT_LT(rel(m.classical.gain_margin_rad_s, kPi / (2 * delay)), 1e-10);
  EXPECT_EQ(m.classical.gain_margin_down_db, -std::numeric_limits<double>::infinity());
}

TEST(LoopMargins, LongDelayGivesNegativePhaseMarginAndADownwardGainMargin) {
  // L = e^{-2s} / s: PM = 90 - 2 rad = -24.6 deg at w = 1; the first phase
  // crossover, pi/4, lies below the gain crossover (|L| = 4/pi > 1 there).
  const double delay = 2.0;
  const ClassicalMargins m =
      compute_classical_margins(transfer({1}, {1, 0}, 0.0, delay), log_grid(1e-2, 1e2, 2000), 0.0);
  EXPECT_NEAR(m.phase_margin_deg, 90.0 - delay * kDeg, 1e-8);
  EXPECT_LT(m.phase_margin_deg, 0.0);
  EXPECT_LT(rel(m.gain_margin_down_rad_s, kPi / (2 * delay)), 1e-10);
  EXPECT_NEAR(m.gain_margin_down_db, 20 * std::log10(kPi / (2 * delay)), 1e-8);
  EXPECT_NEAR(m.gain_margin_up_db, 20 * std::log10(5 * kPi / (2 * delay)), 1e-8);
  EXPECT_EQ(m.gain_margin_db, m.gain_margin_down_db);  // -2.1 dB is nearer 0 than +11.9 dB
}

TEST(LoopMargins, PhaseMarginIsTheCrossoverNearestMinusOneInPhase) {
  // k/s times a lightly damped resonance at 10 rad/s whose peak lifts |L|
  // above 1: three gain crossovers, phase margins about +90, +39 and -35 deg.
  const double k = 0.5, wr = 10, zeta = 0.02;
  const LoopTransfer loop = transfer({k * wr * wr}, {1, 2 * zeta * wr, wr * wr, 0});
  const ClassicalMargins m = compute_classical_margins(loop, log_grid(1e-2, 1e3, 800), 0.0);
  ASSERT_EQ(m.gain_crossovers.size(), 3u);
  double smallest = std::numeric_limits<double>::infinity();
  for (const GainCrossover& c : m.gain_crossovers) {
    EXPECT_NEAR(std::abs(loop(c.frequency_rad_s)), 1.0, 1e-10);
    EXPECT_NEAR(c.phase_margin_deg, std::arg(-loop(c.frequency_rad_s)) * kDeg, 1e-12);
    if (std::abs(c.phase_margin_deg) < std::abs(smallest)) smallest = c.phase_margin_deg;
  }
  EXPECT_NEAR(m.gain_crossovers[0].phase_margin_deg, 90.0, 1.0);  // k/s well below resonance
  EXPECT_LT(smallest, 0.0);
  EXPECT_EQ(m.phase_margin_deg, smallest);
  // Past the resonance peak the phase is below -180, so L crosses the
  // negative real axis at the peak itself, outside the unit circle.
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
  EXPECT_LT(m.gain_margin_db, 0.0);
  EXPECT_NEAR(std::arg(-loop(m.gain_margin_rad_s)), 0.0, 1e-9);
}

TEST(LoopMargins, PhaseMarginSelectionPrefersSmallestMagnitudeOverMostNegative) {
  // A made-up response (not a rational loop) with |L| = exp((ln 2)^2 - ln(w/2)^2),
  // which is 1 at w = 1 and w = 4, and angle L = -180 + pm(w) deg with pm
  // running linearly in ln w from -50 deg at w = 1 to +20 deg at w = 4.
  auto pm = [](double w) { return -50.0 + 70.0 * std::log(w) / std::log(4.0); };
  const LoopTransfer loop = [&pm](double w) {
    const double ln2 = std::log(2.0), x = std::log(w / 2);
    return std::polar(std::exp(ln2 * ln2 - x * x), (-180.0 + pm(w)) / kDeg);
  };
  const ClassicalMargins m = compute_classical_margins(loop, log_grid(1e-1, 1e2, 300), 0.0);
  ASSERT_EQ(m.gain_crossovers.size(), 2u);
  EXPECT_NEAR(m.gain_crossovers[0].phase_margin_deg, -50.0, 1e-8);
  EXPECT_NEAR(m.gain_crossovers[1].phase_margin_deg, 20.0, 1e-8);
  EXPECT_NEAR(m.phase_margin_deg, 20.0, 1e-8);  // 20 deg of lead reaches -1 first
  EXPECT_LT(rel(m.phase_margin_rad_s, 4.0), 1e-10);
  // pm(w) = 0 at w = 4^(5/7), where |L| gives the only gain margin.
  const double wp = std::pow(4.0, 5.0 / 7.0), x = std::log(wp / 2), ln2 = std::log(2.0);
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
  EXPECT_LT(rel(m.gain_margin_rad_s, wp), 1e-10);
  EXPECT_NEAR(m.gain_margin_db, -20 * (ln2 * ln2 - x * x) / std::log(10.0), 1e-9);
}

TEST(LoopMargins, PhaseJumpAtAZeroAndPositiveRealCrossingAreNoPhaseCrossovers) {
  // L = (s^2 + 1)(s + 1) / (s^2 (s/100 + 1)^2): the zero at w = 1 flips the
  // phase by 180 deg (angle(-L) changes sign there by less than 180 deg), and
  // L later crosses the positive real axis. Neither is a phase crossover;
  // angle L never reaches -180 deg on the band.
  const LoopTransfer loop = transfer({1, 1, 1, 1}, {1e-4, 0.02, 1, 0, 0});
  const ClassicalMargins m = compute_classical_margins(loop, log_grid(1e-2, 1e4, 600), 0.0);
  EXPECT_TRUE(m.phase_crossovers.empty());
  EXPECT_EQ(m.gain_margin_db, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(m.gain_crossovers.empty());
}

TEST(LoopMargins, SecondOrderLoopPhaseMarginAndResonantPeakInClosedForm) {
  // L = k / (s (s + a)): |L| = 1 at w^2 = (sqrt(a^4 + 4 k^2) - a^2) / 2,
  // PM = atan(a / w); T = k / (s^2 + a s + k), wn = sqrt(k), zeta = a / (2 wn).
  const double k = 4.0, a = 1.5;
  const LoopMargins m =
      compute_loop_margins(transfer({k}, {1, a, 0}), log_grid(1e-3, 1e3, 400), 0.0);
  const double wc = std::sqrt((std::sqrt(a * a * a * a + 4 * k * k) - a * a) / 2);
  EXPECT_LT(rel(m.classical.phase_margin_rad_s, wc), 1e-10);
  EXPECT_NEAR(m.classical.phase_margin_deg, std::atan(a / wc) * kDeg, 1e-8);
  EXPECT_TRUE(m.classical.phase_crossovers.empty());
  EXPECT_EQ(m.classical.gain_margin_db, std::numeric_limits<double>::infinity());
  const double wn = std::sqrt(k), zeta = a / (2 * wn);
  EXPECT_LT(rel(m.peak_complementary, 1.0 / (2 * zeta * std::sqrt(1 - zeta * zeta))), 1e-12);
  EXPECT_LT(rel(m.peak_complementary_rad_s, wn * std::sqrt(1 - 2 * zeta * zeta)), 1e-6);
  EXPECT_NEAR(m.peak_complementary_db, 20 * std::log10(m.peak_complementary), 1e-12);
}

TEST(LoopMargins, ThirdOrderLagGainMarginAtRootThree) {
  // L = K / (s + 1)^3: phase -180 at w = sqrt(3) where |L| = K / 8.
  const double gain = 4.0;
  const ClassicalMargins m =
      compute_classical_margins(transfer({gain}, {1, 3, 3, 1}), log_grid(1e-2, 1e2, 200), 0.0);
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
  EXPECT_LT(rel(m.gain_margin_rad_s, std::sqrt(3.0)), 1e-10);
  EXPECT_NEAR(m.gain_margin_db, 20 * std::log10(8.0 / gain), 1e-9);
  EXPECT_EQ(m.gain_margin_up_db, m.gain_margin_db);
  const double wc = std::sqrt(std::pow(gain, 2.0 / 3.0) - 1.0);
  EXPECT_LT(rel(m.phase_margin_rad_s, wc), 1e-10);
  EXPECT_NEAR(m.phase_margin_deg, 180.0 - 3 * std::atan(wc) * kDeg, 1e-8);
  EXPECT_GT(m.loop_evaluations, 200);
}

TEST(LoopMargins, DiscreteIntegratorHasItsGainMarginAtNyquist) {
  // L(z) = k Ts / (z - 1) = k Ts e^{-j theta/2} / (2 j sin(theta/2)), theta = w Ts:
  // |L| = 1 at theta = 2 asin(k Ts / 2); phase -90 - theta/2; at Nyquist L = -k Ts / 2.
  const double k = 20.0, ts = 0.01;
  const std::vector<double> grid = log_grid(1e-2, 0.999 * kPi / ts, 400);
  const ClassicalMargins m = compute_classical_margins(transfer({k * ts}, {1, -1}, ts), grid, ts);
  const double theta = 2 * std::asin(k * ts / 2);
  EXPECT_LT(rel(m.phase_margin_rad_s, theta / ts), 1e-10);
  EXPECT_NEAR(m.phase_margin_deg, 90.0 - theta / 2 * kDeg, 1e-8);
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
  EXPECT_EQ(m.gain_margin_rad_s, kPi / ts);
  EXPECT_NEAR(m.gain_margin_db, 20 * std::log10(2 / (k * ts)), 1e-9);

  // Without the band-edge test a grid that stops short of Nyquist misses it.
  LoopMarginOptions no_edges;
  no_edges.check_band_edges = false;
  const ClassicalMargins blind =
      compute_classical_margins(transfer({k * ts}, {1, -1}, ts), grid, ts, no_edges);
  EXPECT_TRUE(blind.phase_crossovers.empty());
}

TEST(LoopMargins, DiscreteDelayedIntegratorInClosedForm) {
  // L(z) = k Ts / (z (z - 1)): phase -90 - 3 theta / 2 is -180 at theta = pi/3,
  // where |L| = k Ts / (2 sin(pi/6)) = k Ts.
  const double k = 20.0, ts = 0.01;
  const ClassicalMargins m = compute_classical_margins(transfer({k * ts}, {1, -1, 0}, ts),
                                                       log_grid(1e-2, 0.999 * kPi / ts, 400), ts);
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
  EXPECT_LT(rel(m.gain_margin_rad_s, kPi / (3 * ts)), 1e-10);
  EXPECT_NEAR(m.gain_margin_db, -20 * std::log10(k * ts), 1e-9);
  const double theta = 2 * std::asin(k * ts / 2);
  EXPECT_LT(rel(m.phase_margin_rad_s, theta / ts), 1e-10);
  EXPECT_NEAR(m.phase_margin_deg, 90.0 - 1.5 * theta * kDeg, 1e-8);
}

TEST(LoopMargins, ConditionallyStableLoopHasUpwardAndDownwardMargins) {
  // L = k (s + 1)^2 / (s^3 (s/p + 1)^2). Im L = 0 where x = w^2 solves
  // x^2 + (4p - p^2 - 1) x + p^2 = 0; both roots cross the negative real axis.
  const double k = 2.0, p = 10.0;
  const LoopTransfer loop = transfer({k, 2 * k, k}, {1 / (p * p), 2 / p, 1, 0, 0, 0});
  const ClassicalMargins m = compute_classical_margins(loop, log_grid(1e-2, 1e3, 500), 0.0);
  const double b = 4 * p - p * p - 1;
  const double x_low = (-b - std::sqrt(b * b - 4 * p * p)) / 2;
  const double x_high = (-b + std::sqrt(b * b - 4 * p * p)) / 2;
  auto magnitude = [&](double x) { return k * (1 + x) / (std::pow(x, 1.5) * (1 + x / (p * p))); };
  ASSERT_EQ(m.phase_crossovers.size(), 2u);
  EXPECT_LT(rel(m.gain_margin_down_rad_s, std::sqrt(x_low)), 1e-10);
  EXPECT_NEAR(m.gain_margin_down_db, -20 * std::log10(magnitude(x_low)), 1e-9);
  EXPECT_LT(rel(m.gain_margin_up_rad_s, std::sqrt(x_high)), 1e-10);
  EXPECT_NEAR(m.gain_margin_up_db, -20 * std::log10(magnitude(x_high)), 1e-9);
  ASSERT_LT(m.gain_margin_down_db, 0.0);
  ASSERT_GT(m.gain_margin_up_db, 0.0);
  // The downward margin (-7.65 dB) is nearer 0 dB than the upward one (+15.6 dB).
  EXPECT_EQ(m.gain_margin_db, m.gain_margin_down_db);
  EXPECT_EQ(m.gain_margin_rad_s, m.gain_margin_down_rad_s);

  // The margins are where the closed loop s^3 (s/p + 1)^2 + c k (s + 1)^2
  // changes stability as the gain factor c moves.
  auto closed_loop_abscissa = [&](double c) {
    return max_real_root({1 / (p * p), 2 / p, 1, c * k, 2 * c * k, c * k});
  };
  const double up = std::pow(10.0, m.gain_margin_up_db / 20);
  const double down = std::pow(10.0, m.gain_margin_down_db / 20);
  EXPECT_LT(closed_loop_abscissa(1.0), 0.0);
  EXPECT_LT(closed_loop_abscissa(up * (1 - 1e-6)), 0.0);
  EXPECT_GT(closed_loop_abscissa(up * (1 + 1e-6)), 0.0);
  EXPECT_LT(closed_loop_abscissa(down * (1 + 1e-6)), 0.0);
  EXPECT_GT(closed_loop_abscissa(down * (1 - 1e-6)), 0.0);
}

TEST(LoopMargins, PhaseCrossoverAtZeroFrequencyIsFoundAtTheBandEdge) {
  // L = -0.5 / (s + 1): stable closed loop, L(0) = -0.5 is on the negative
  // real axis, so doubling the gain destabilises (GM = 6.02 dB at w = 0).
  const ClassicalMargins m =
      compute_classical_margins(transfer({-0.5}, {1, 1}), log_grid(1e-3, 1e3, 200), 0.0);
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
  EXPECT_EQ(m.gain_margin_rad_s, 0.0);
  EXPECT_NEAR(m.gain_margin_db, 20 * std::log10(2.0), 1e-12);
}

// max |S - 1/2|, |S|, |T| on 1e5 log-spaced points, evaluated directly.
struct BruteForce {
  double disk = 0, s = 0, t = 0;
};
BruteForce brute_force(const LoopTransfer& loop, double w0, double w1) {
  BruteForce b;
  for (double w : log_grid(w0, w1, 100000)) {
    const cd l = loop(w);
    const cd s = 1.0 / (1.0 + l);
    b.disk = std::max(b.disk, std::abs(s - 0.5));
    b.s = std::max(b.s, std::abs(s));
    b.t = std::max(b.t, std::abs(l / (1.0 + l)));
  }
  return b;
}

TEST(LoopMargins, DiskMarginAndPeaksMatchADenseGrid) {
  struct Case {
    const char* name;
    LoopTransfer loop;
    double ts, w0, w1;
  };
  const double ts = 0.01;
  const std::vector<Case> cases = {
      {"third-order lag", transfer({4}, {1, 3, 3, 1}), 0.0, 1e-2, 1e2},
      {"conditionally stable", transfer({2, 4, 2}, {0.01, 0.2, 1, 0, 0, 0}), 0.0, 1e-2, 1e3},
      {"lightly damped", transfer({0.5, 0.5}, {1, 0.1, 1, 0}), 0.0, 1e-2, 1e2},
      {"delayed integrator", transfer({1}, {1, 0}, 0.0, 0.5), 0.0, 1e-2, 1e2},
      {"discrete PI on a lag", transfer({0.4, -0.38}, {1, -1.9, 0.9}, ts), ts, 1e-2,
       0.999 * kPi / ts},
  };
  for (const Case& c : cases) {
    // A coarse 120-point grid: the refinement, not the grid, finds the peaks.
    const LoopMargins m = compute_loop_margins(c.loop, log_grid(c.w0, c.w1, 120), c.ts);
    const BruteForce b = brute_force(c.loop, c.w0, c.w1);
    EXPECT_LT(rel(m.disk.alpha, 1.0 / b.disk), 1e-6) << c.name;
    EXPECT_LE(m.disk.alpha, (1.0 / b.disk) * (1 + 1e-12)) << c.name;  // refined max >= grid max
    EXPECT_LT(rel(m.peak_sensitivity, b.s), 1e-6) << c.name;
    EXPECT_LT(rel(m.peak_complementary, b.t), 1e-6) << c.name;
    EXPECT_NEAR(m.disk.gain_margin_db, disk_gain_margin_db(m.disk.alpha), 1e-12) << c.name;
    EXPECT_NEAR(m.disk.phase_margin_deg, disk_phase_margin_deg(m.disk.alpha), 1e-12) << c.name;
    const DiskMargin alone = compute_disk_margin(c.loop, log_grid(c.w0, c.w1, 120), c.ts);
    EXPECT_EQ(alone.alpha, m.disk.alpha) << c.name;
  }
}

TEST(LoopMargins, DiskMarginGuaranteesAreConservativeAgainstClassical) {
  // The disk's gain and phase margins hold simultaneously, so each is at
  // most the classical one.
  const LoopMargins m =
      compute_loop_margins(transfer({4}, {1, 3, 3, 1}), log_grid(1e-2, 1e2, 400), 0.0);
  EXPECT_LT(m.disk.gain_margin_db, m.classical.gain_margin_db);
  EXPECT_LT(m.disk.phase_margin_deg, m.classical.phase_margin_deg);
  EXPECT_GT(m.disk.gain_margin_db, 0.0);
}

TEST(DiskMarginFormulas, RequiredAlphaAndGuaranteedMargins) {
  // 2 tan(22.5 deg) = 2 (sqrt 2 - 1).
  EXPECT_NEAR(required_disk_alpha(6.0, 45.0), 2 * (std::sqrt(2.0) - 1), 1e-15);
  EXPECT_NEAR(required_disk_alpha(6.0, 45.0), 0.8284, 5e-5);
  const double g = std::pow(10.0, 12.0 / 20);
  EXPECT_NEAR(required_disk_alpha(12.0, 30.0), 2 * (g - 1) / (g + 1), 1e-15);  // gain-bound
  // The guarantees invert the requirement.
  EXPECT_NEAR(disk_phase_margin_deg(required_disk_alpha(0.0, 45.0)), 45.0, 1e-12);
  EXPECT_NEAR(disk_gain_margin_db(required_disk_alpha(6.0, 0.0)), 6.0, 1e-12);
  EXPECT_NEAR(disk_gain_margin_db(2 * (std::sqrt(2.0) - 1)), 20 * std::log10(1 + std::sqrt(2.0)),
              1e-12);
  EXPECT_EQ(disk_gain_margin_db(2.0), std::numeric_limits<double>::infinity());
  EXPECT_NEAR(disk_phase_margin_deg(2.0), 90.0, 1e-12);
  EXPECT_THROW(required_disk_alpha(-1.0, 45.0), InputError);
  EXPECT_THROW(required_disk_alpha(6.0, 180.0), InputError);
}

TEST(LoopMargins, BadInputIsReported) {
  const LoopTransfer loop = transfer({1}, {1, 1});
  EXPECT_THROW(compute_loop_margins(loop, {1.0}, 0.0), InputError);
  EXPECT_THROW(compute_loop_margins(loop, {1.0, 0.5, 2.0}, 0.0), InputError);
  EXPECT_THROW(compute_loop_margins(loop, {-1.0, 1.0}, 0.0), InputError);
  EXPECT_THROW(compute_loop_margins(loop, {1.0, 2.0}, -0.01), InputError);
  // 400 rad/s is above Nyquist (314 rad/s) at Ts = 0.01 s.
  EXPECT_THROW(compute_loop_margins(loop, {1.0, 400.0}, 0.01), InputError);
  const LoopTransfer nan_loop = [](double) { return cd(std::nan(""), 0.0); };
  EXPECT_THROW(compute_loop_margins(nan_loop, {1.0, 2.0}, 0.0), NumericalError);
}

// ---------------------------------------------------------------------------
// octave-control fixture: tests/fixtures/margins/make_margin_fixtures.m

nlohmann::json load_fixture() {
  const std::string path = AEROTUNE_SOURCE_DIR "/tests/fixtures/margins/margins.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return nlohmann::json::parse(in);
}

std::vector<double> numbers(const nlohmann::json& array) {
  std::vector<double> v;
  for (const auto& x : array) v.push_back(x.get<double>());
  return v;
}

TEST(LoopMarginsFixture, MatchesOctaveControl) {
  const nlohmann::json fixture = load_fixture();
  ASSERT_GE(fixture.at("loops").size(), 6u);
  for (const auto& c : fixture.at("loops")) {
    const std::string name = c.at("name");
    SCOPED_TRACE(name);
    const double ts = c.at("ts");
    const LoopTransfer loop = transfer(numbers(c.at("num")), numbers(c.at("den")), ts);
    const std::vector<double> grid =
        log_grid(c.at("w_min"), ts > 0 ? 0.999 * kPi / ts : c.at("w_max").get<double>(), 600);

    // Our evaluation of the loop agrees with octave's bode.
    const auto& bode = c.at("bode");
    const std::vector<double> w = numbers(bode.at("w")), mag = numbers(bode.at("mag")),
                              phase = numbers(bode.at("phase_deg"));
    for (std::size_t i = 0; i < w.size(); ++i) {
      const cd expected = std::polar(mag[i], phase[i] / kDeg);
      EXPECT_LT(std::abs(loop(w[i]) - expected), 1e-10 * mag[i]) << "w = " << w[i];
    }

    const LoopMargins m = compute_loop_margins(loop, grid, ts);

    // Every crossover, from octave's polynomial roots.
    const std::vector<double> wp = numbers(c.at("phase_crossover_w")),
                              gm = numbers(c.at("phase_crossover_gm_db"));
    ASSERT_EQ(m.classical.phase_crossovers.size(), wp.size());
    for (std::size_t i = 0; i < wp.size(); ++i) {
      EXPECT_LT(rel(m.classical.phase_crossovers[i].frequency_rad_s, wp[i]), 1e-8);
      EXPECT_NEAR(m.classical.phase_crossovers[i].gain_margin_db, gm[i], 1e-7);
    }
    const std::vector<double> wg = numbers(c.at("gain_crossover_w")),
                              pm = numbers(c.at("gain_crossover_pm_deg"));
    ASSERT_EQ(m.classical.gain_crossovers.size(), wg.size());
    for (std::size_t i = 0; i < wg.size(); ++i) {
      EXPECT_LT(rel(m.classical.gain_crossovers[i].frequency_rad_s, wg[i]), 1e-8);
      EXPECT_NEAR(m.classical.gain_crossovers[i].phase_margin_deg, pm[i], 1e-6);
    }

    // octave's margin(): its gain margin is the smallest upward one when one
    // exists (else the largest downward), and its phase margin is the
    // smallest of 180 + angle L in [0, 360). The loops are chosen so
    // octave's choice and ours coincide.
    const nlohmann::json& om = c.at("margin");
    if (om.at("gm_db").is_null()) {
      EXPECT_EQ(m.classical.gain_margin_db, std::numeric_limits<double>::infinity());
    } else {
      const double expected = om.at("gm_db");
      const double ours =
          expected >= 0 ? m.classical.gain_margin_up_db : m.classical.gain_margin_down_db;
      EXPECT_NEAR(ours, expected, 1e-7);
      EXPECT_LT(
          rel(expected >= 0 ? m.classical.gain_margin_up_rad_s : m.classical.gain_margin_down_rad_s,
              om.at("w_gm").get<double>()),
          1e-8);
    }
    if (om.at("pm_deg").is_null()) {
      EXPECT_EQ(m.classical.phase_margin_deg, std::numeric_limits<double>::infinity());
    } else {
      EXPECT_NEAR(m.classical.phase_margin_deg, om.at("pm_deg").get<double>(), 1e-6);
      EXPECT_LT(rel(m.classical.phase_margin_rad_s, om.at("w_pm").get<double>()), 1e-8);
    }

    // H-infinity norms (SLICOT AB13DD) of S, T and S - 1/2.
    EXPECT_LT(rel(m.peak_sensitivity, c.at("peak_s")), 1e-7);
    // With an integrator, sup |T| = |T(0)| = 1 lies below the grid: then ours
    // is the value at the grid's lowest point, never above octave's.
    if (c.at("peak_t_w").get<double>() >= grid.front()) {
      EXPECT_LT(rel(m.peak_complementary, c.at("peak_t")), 1e-7);
    }
    EXPECT_LE(m.peak_complementary, c.at("peak_t").get<double>() * (1 + 1e-9));
    EXPECT_LE(m.peak_sensitivity, c.at("peak_s").get<double>() * (1 + 1e-9));
    EXPECT_LT(rel(m.disk.peak_s_minus_half, c.at("peak_s_minus_half")), 1e-7);
    EXPECT_LT(rel(m.disk.alpha, 1.0 / c.at("peak_s_minus_half").get<double>()), 1e-7);
    EXPECT_LT(rel(m.peak_sensitivity_rad_s, c.at("peak_s_w")), 1e-3);
    EXPECT_LT(rel(m.disk.frequency_rad_s, c.at("peak_s_minus_half_w")), 1e-3);
  }
}

}  // namespace
}  // namespace aerotune
