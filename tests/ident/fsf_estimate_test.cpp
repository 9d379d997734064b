// Step-response estimation on simulated relay experiments with known truth.
#include "aerotune/ident/fsf_estimate.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "aerotune/core/error.hpp"
#include "aerotune/ident/fsf_regressors.hpp"
#include "aerotune/ident/relay.hpp"
#include "ident/coverage_check.hpp"
#include "ident/test_systems.hpp"

namespace aerotune {
namespace {

constexpr double kDt = 0.01;

// y(k) = sum_i g(i) u(k - i), u = 0 before the record.
Eigen::VectorXd convolve(const Eigen::VectorXd& g, const Eigen::VectorXd& u) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(u.size());
  for (Eigen::Index k = 0; k < u.size(); ++k)
    for (Eigen::Index i = 0; i < g.size() && i <= k; ++i) y(k) += g(i) * u(k - i);
  return y;
}

Eigen::VectorXd cumsum(const Eigen::VectorXd& g, int samples) {
  Eigen::VectorXd s(samples);
  double acc = 0.0;
  for (int m = 0; m < samples; ++m) {
    if (m < g.size()) acc += g(m);
    s(m) = acc;
  }
  return s;
}

// An FIR of length N inside the FSF model set: the impulse response made
// from theta (the second-order loop's frequency response at the w_l).
Eigen::VectorXd band_limited_fir(int n_settle, int n) {
  const StateSpace sys = testing::second_order(kDt, 5.0, 0.4);
  const Eigen::VectorXd w = fsf_frequencies(n_settle, n);
  Eigen::VectorXd theta(n);
  for (int l = 0; l < w.size(); ++l) {
    const std::complex<double> z = std::polar(1.0, w(l));
    const Eigen::MatrixXcd zi = z * Eigen::MatrixXcd::Identity(2, 2) - sys.a().cast<std::complex<double>>();
    const std::complex<double> g =
        (sys.c().cast<std::complex<double>>() * zi.inverse() * sys.b().cast<std::complex<double>>())(0, 0);
    if (l == 0) theta(0) = g.real();
    else {
      theta(2 * l - 1) = g.real();
      theta(2 * l) = g.imag();
    }
  }
  return fsf_impulse_responses(n_settle, n) * theta;
}

TEST(FsfEstimate, NoiseFreeFirLengthSystemIsExact) {
  const int n_settle = 200, n = 21;
  const Eigen::VectorXd g = band_limited_fir(n_settle, n);
  RelayOptions ro;
  ro.duration_s = 12.0;
  const RelayExperiment e = run_relay_experiment(testing::second_order(kDt, 5.0, 0.4), {}, ro);
  const Eigen::VectorXd y = convolve(g, e.u);
  FsfOptions o;
  o.settling_samples = n_settle;
  o.num_frequencies = n;
  o.sample_time = kDt;
  o.step_samples = 300;
  const FsfEstimate est = estimate_step_response(e.u, y, o);
  const Eigen::VectorXd truth = cumsum(g, 300);
  EXPECT_LT((est.step - truth).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(est.gls.summary.termination, GlsTermination::kExactFit) << est.gls.summary.message;
  EXPECT_LT(est.sigma.maxCoeff(), 1e-9);
  EXPECT_NEAR(est.t(299), 2.99, 1e-12);
  // The frequency points are the FIR's own DFT values.
  for (const FsfFrequencyPoint& p : est.frequency_points) {
    std::complex<double> dft = 0.0;
    for (int k = 0; k < n_settle; ++k) dft += g(k) * std::polar(1.0, -p.w_rad_per_sample * k);
    EXPECT_LT(std::abs(p.value - dft), 1e-9) << "l = " << p.index;
    EXPECT_NEAR(p.w_rad_s, p.w_rad_per_sample / kDt, 1e-12);
  }
}

TEST(FsfEstimate, ArbitraryFirWithAllFrequenciesIsExact) {
  // n = N: every FIR of length N is in the model set.
  const int n_settle = 51;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::VectorXd g(n_settle), u(600);
  for (int k = 0; k < n_settle; ++k) g(k) = uni(rng);
  for (int k = 0; k < u.size(); ++k) u(k) = uni(rng) > 0 ? 1.0 : -1.0;
  FsfOptions o;
  o.settling_samples = n_settle;
  o.num_frequencies = n_settle;
  o.sample_time = kDt;
  const FsfEstimate est = estimate_step_response(u, convolve(g, u), o);
  EXPECT_LT((est.step - cumsum(g, n_settle)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(FsfEstimate, DiscardTransientHandlesARecordNotStartedFromRest) {
  const int n_settle = 200, n = 21;
  const Eigen::VectorXd g = band_limited_fir(n_settle, n);
  RelayOptions ro;
  ro.duration_s = 15.0;
  const RelayExperiment e = run_relay_experiment(testing::second_order(kDt, 5.0, 0.4), {}, ro);
  const Eigen::VectorXd y_full = convolve(g, e.u);
  const int cut = 250;  // the record starts mid-experiment
  const Eigen::VectorXd u = e.u.tail(e.u.size() - cut), y = y_full.tail(y_full.size() - cut);
  FsfOptions o;
  o.settling_samples = n_settle;
  o.num_frequencies = n;
  o.sample_time = kDt;
  o.start = FsfStartCondition::kDiscardTransient;
  const FsfEstimate est = estimate_step_response(u, y, o);
  EXPECT_EQ(est.regression_rows, u.size() - n_settle + 1);
  EXPECT_LT((est.step - cumsum(g, n_settle)).cwiseAbs().maxCoeff(), 1e-9);
  o.start = FsfStartCondition::kAtRest;  // wrong assumption: visibly off
  const FsfEstimate wrong = estimate_step_response(u, y, o);
  EXPECT_GT((wrong.step - cumsum(g, n_settle)).cwiseAbs().maxCoeff(), 1e-3);
}

using testing::check_coverage;
using testing::kSeeds;
using testing::Outcome;
using testing::run_scenario;
using testing::Scenario;

// The three loops of the done-when: first order (tau 0.5 s), second order
// with 25 % overshoot (wn 5 rad/s, zeta 0.4), the R-50 roll loop. N covers
// the settling time with margin; n keeps the relay's fundamentals and first
// harmonics inside the modelled band (the relay on these loops oscillates
// at 5-18 rad/s, above the 12.6 rad/s that n = 21, N = 500 would keep).
std::vector<Scenario> scenarios() {
  return {{"first order", testing::first_order(kDt, 0.5), 400, 61, 0.3, 0.15},
          {"second order", testing::second_order(kDt, 5.0, 0.4), 300, 41, 0.3, 0.1},
          {"R-50 roll loop", testing::r50_roll_loop(kDt), 600, 81, 0.5, 0.1}};
}

// White measurement noise, std 0.01 (relay amplitude 0.3-0.5).
TEST(FsfEstimate, WhiteNoiseFirstOrder) { check_coverage(scenarios()[0], 0.01, 0, 0, 0.035); }
TEST(FsfEstimate, WhiteNoiseSecondOrder) { check_coverage(scenarios()[1], 0.01, 0, 0, 0.02); }
TEST(FsfEstimate, WhiteNoiseR50RollLoop) { check_coverage(scenarios()[2], 0.01, 0, 0, 0.06); }

// AR(1) output disturbance, pole 0.9 (corner ~10 rad/s), std 0.02: its
// power at DC is 19x that of white noise of the same std, where the relay
// excites least, hence the larger errors.
TEST(FsfEstimate, ColouredNoiseFirstOrder) { check_coverage(scenarios()[0], 0, 0.02, 0.9, 0.2); }
TEST(FsfEstimate, ColouredNoiseSecondOrder) { check_coverage(scenarios()[1], 0, 0.02, 0.9, 0.18); }
TEST(FsfEstimate, ColouredNoiseR50RollLoop) { check_coverage(scenarios()[2], 0, 0.02, 0.9, 0.45); }

// The same over 20 seeds (about 15 s): run on demand with
// --gtest_also_run_disabled_tests to see how far the fixed-seed figures
// above are typical. The floor here is 85 %: over many records the closed-
// loop coloured-noise cases sit near 90 %, not comfortably above it.
TEST(FsfEstimate, DISABLED_CoverageOverTwentySeeds) {
  for (const Scenario& s : scenarios()) {
    for (int coloured = 0; coloured < 2; ++coloured) {
      Outcome o;
      for (std::uint64_t seed = 1; seed <= 20; ++seed)
        run_scenario(s, coloured ? 0.0 : 0.01, coloured ? 0.02 : 0.0, 0.9, seed, o);
      const double coverage = 100.0 * o.inside / o.samples;
      std::printf("%s, %s noise: within +-2 sigma at %.1f %%, rms %.4f (OLS %.1f %%, rms %.4f)\n",
                  s.name, coloured ? "coloured" : "white", coverage,
                  std::sqrt(o.sq_error / o.samples), 100.0 * o.ols_inside / o.samples,
                  std::sqrt(o.ols_sq_error / o.samples));
      EXPECT_GE(coverage, 85.0) << s.name;
    }
  }
}

TEST(FsfEstimate, GlsIsCloserThanOlsUnderDrift) {
  // Slow coloured disturbance (pole 0.98, std 0.05) plus white noise 0.002
  // on the second-order loop: OLS is pulled by the drift and its white-noise
  // covariance is wrong; GLS whitens the data first.
  const Scenario s = scenarios()[1];
  Outcome o;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) run_scenario(s, 0.002, 0.05, 0.98, seed, o);
  const double gls_rms = std::sqrt(o.sq_error / o.samples);
  const double ols_rms = std::sqrt(o.ols_sq_error / o.samples);
  const std::string figures = fmt::format(
      "GLS rms {:.4f}, within 2 sigma {:.1f} %; OLS rms {:.4f}, within 2 sigma {:.1f} % ({} seeds)",
      gls_rms, 100.0 * o.inside / o.samples, ols_rms, 100.0 * o.ols_inside / o.samples, kSeeds);
  EXPECT_LT(gls_rms, 0.6 * ols_rms) << figures;
  EXPECT_GT(o.inside, o.ols_inside + o.samples / 4) << figures;
  std::printf("%s\n", figures.c_str());
}

TEST(FsfEstimate, MetricsOfTheEstimateMatchTheLoop) {
  // Second-order loop, noise-free record (what remains is the FSF model's
  // truncation), white-noise fit (a noise model fitted to the truncation
  // residual would only distort it): overshoot ~25.6 %, rise 0.29 s.
  const Scenario s = scenarios()[1];
  RelayOptions ro;
  ro.hysteresis = s.eps;
  const RelayExperiment e = run_relay_experiment(s.sys, {}, ro);
  FsfOptions o;
  o.settling_samples = s.settling_samples;
  o.num_frequencies = s.num_frequencies;
  o.sample_time = kDt;
  o.gls.ar_order = 0;
  // A 5 % band: a 2 % settling time moves by whole ringing periods for a
  // 1 % error in the estimate.
  o.metrics.settling_band_fraction = 0.05;
  const FsfEstimate est = estimate_step_response(e.u, e.y, o);
  const StepMetrics truth =
      step_metrics(est.t, testing::true_step(s.sys, s.settling_samples), 1.0, o.metrics);
  EXPECT_TRUE(est.metrics_note.empty());
  EXPECT_NEAR(est.metrics.overshoot_pct, truth.overshoot_pct, 2.0);
  EXPECT_GT(truth.overshoot_pct, 20.0);
  EXPECT_NEAR(est.metrics.rise_time_s, truth.rise_time_s, 0.01);
  EXPECT_NEAR(est.metrics.settling_time_s, truth.settling_time_s, 0.15);
  EXPECT_NEAR(est.metrics.final_value, 1.0, 0.015);
}

TEST(FsfEstimate, BadRecordsAreInputErrors) {
  FsfOptions o;
  o.settling_samples = 100;
  o.num_frequencies = 11;
  o.sample_time = kDt;
  const Eigen::VectorXd u = Eigen::VectorXd::Ones(200);
  EXPECT_THROW(estimate_step_response(u, Eigen::VectorXd::Ones(199), o), InputError);
  Eigen::VectorXd y = Eigen::VectorXd::Ones(200);
  y(17) = std::nan("");
  try {
    estimate_step_response(u, y, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sample 17"), std::string::npos) << e.what();
  }
  try {
    estimate_step_response(u.head(100), u.head(100), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("needs at least 122"), std::string::npos) << e.what();
  }
  o.num_frequencies = 12;
  EXPECT_THROW(o.validate(), InputError);
  o.num_frequencies = 11;
  o.sample_time = -1.0;
  EXPECT_THROW(o.validate(), InputError);
}

}  // namespace
}  // namespace aerotune
