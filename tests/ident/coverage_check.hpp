// Coverage of the FSF step estimate on simulated relay experiments with a
// known truth: one scenario, several fixed seeds pooled. Shared by the
// ident tests that check the "within +-2 sigma at >= 90 %".
#pragma once

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "aerotune/ident/fsf_estimate.hpp"
#include "aerotune/ident/relay.hpp"
#include "ident/test_systems.hpp"

namespace aerotune::testing {

// One simulated experiment on a known loop and its estimate.
struct Scenario {
  const char* name;
  StateSpace sys;
  int settling_samples;
  int num_frequencies;
  double d;
  double eps;
};

struct Outcome {
  int inside = 0;  // samples with |g_m - truth_m| <= 2 sigma_m
  int samples = 0;
  double sq_error = 0.0;
  int ols_inside = 0;
  double ols_sq_error = 0.0;
};

inline void run_scenario(const Scenario& s, double noise_std, double dist_std, double dist_pole,
                         std::uint64_t seed, Outcome& out) {
  RelayOptions ro;
  ro.amplitude = s.d;
  ro.hysteresis = s.eps;
  ro.noise_std = noise_std;
  ro.disturbance_std = dist_std;
  ro.disturbance_pole = dist_pole;
  ro.seed = seed;
  const RelayExperiment e = run_relay_experiment(s.sys, {}, ro);
  FsfOptions o;
  o.settling_samples = s.settling_samples;
  o.num_frequencies = s.num_frequencies;
  o.sample_time = s.sys.sample_time();
  const FsfEstimate est = estimate_step_response(e.u, e.y, o);
  const Eigen::VectorXd truth = true_step(s.sys, s.settling_samples);
  Eigen::VectorXd ols_step, ols_sigma;
  fsf_step_from_parameters(est.gls.ols_theta, est.gls.ols_covariance, s.settling_samples,
                           s.settling_samples, &ols_step, &ols_sigma);
  for (int m = 0; m < s.settling_samples; ++m) {
    out.inside += std::abs(est.step(m) - truth(m)) <= 2.0 * est.sigma(m);
    out.ols_inside += std::abs(ols_step(m) - truth(m)) <= 2.0 * ols_sigma(m);
  }
  out.samples += s.settling_samples;
  out.sq_error += (est.step - truth).squaredNorm();
  out.ols_sq_error += (ols_step - truth).squaredNorm();
}

constexpr int kSeeds = 6;

// Coverage is pooled over kSeeds fixed seeds: the errors of g_m are strongly
// correlated across m, so one record is nearly one draw; pooling makes the
// figure a property of the method rather than of one noise realisation.
inline void check_coverage(const Scenario& s, double noise_std, double dist_std, double dist_pole,
                           double rms_limit) {
  Outcome o;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed)
    run_scenario(s, noise_std, dist_std, dist_pole, seed, o);
  const double coverage = 100.0 * o.inside / o.samples;
  const double rms = std::sqrt(o.sq_error / o.samples);
  const std::string figures = fmt::format(
      "{}: GLS within +-2 sigma at {:.1f} % of {} samples, rms error {:.4f} (limit {}); OLS "
      "{:.1f} %, rms {:.4f}",
      s.name, coverage, o.samples, rms, rms_limit, 100.0 * o.ols_inside / o.samples,
      std::sqrt(o.ols_sq_error / o.samples));
  EXPECT_GE(coverage, 90.0) << figures;
  EXPECT_LT(rms, rms_limit) << figures;
  std::printf("%s\n", figures.c_str());
}

}  // namespace aerotune::testing
