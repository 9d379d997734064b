#include "aerotune/ident/fsf_estimate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"
#include "aerotune/ident/fsf_regressors.hpp"

namespace aerotune {

const char* to_string(FsfStartCondition condition) {
  switch (condition) {
    case FsfStartCondition::kAtRest: return "at_rest";
    case FsfStartCondition::kDiscardTransient: return "discard_transient";
  }
  return "unknown";
}

void FsfOptions::validate() const {
  if (settling_samples < 2) {
    throw InputError(fmt::format(
        "settling_samples N = {}: must be at least 2 (settling time / sample time)",
        settling_samples));
  }
  if (num_frequencies < 1 || num_frequencies % 2 == 0) {
    throw InputError(
        fmt::format("num_frequencies n = {}: must be odd and at least 1", num_frequencies));
  }
  if (num_frequencies > settling_samples) {
    throw InputError(fmt::format(
        "num_frequencies n = {}: must not exceed settling_samples N = {}", num_frequencies,
        settling_samples));
  }
  if (!(sample_time > 0.0) || !std::isfinite(sample_time)) {
    throw InputError(fmt::format("sample_time = {}: must be finite and > 0 s", sample_time));
  }
  if (step_samples < 0) {
    throw InputError(fmt::format("step_samples = {}: must be >= 0 (0 = N)", step_samples));
  }
  gls.validate();
  if (!(metrics.rise_low_fraction > 0.0 && metrics.rise_low_fraction < metrics.rise_high_fraction &&
        metrics.rise_high_fraction <= 1.0)) {
    throw InputError(fmt::format(
        "metrics.rise_low_fraction = {}, metrics.rise_high_fraction = {}: need 0 < low < high <= 1",
        metrics.rise_low_fraction, metrics.rise_high_fraction));
  }
  if (!(metrics.settling_band_fraction > 0.0) || !std::isfinite(metrics.settling_band_fraction)) {
    throw InputError(fmt::format("metrics.settling_band_fraction = {}: must be finite and > 0",
                                 metrics.settling_band_fraction));
  }
  if (metrics.initial_value != 0.0) {
    throw InputError(fmt::format("metrics.initial_value = {}: the estimated step starts at 0",
                                 metrics.initial_value));
  }
}

int FsfOptions::min_samples() const {
  const int p = gls.ar_order >= 0 ? gls.ar_order : gls.max_ar_order;
  return settling_samples + num_frequencies + p + 1;
}

void fsf_step_from_parameters(const Eigen::VectorXd& theta, const Eigen::MatrixXd& covariance,
                              int settling_samples, int samples, Eigen::VectorXd* step,
                              Eigen::VectorXd* sigma) {
  const int n = static_cast<int>(theta.size());
  const Eigen::MatrixXd q = fsf_step_weights(settling_samples, n, samples);
  *step = q * theta;
  // var(g_m) = Q(m)^T C Q(m), the row sums of (Q C) .* Q.
  const Eigen::MatrixXd qc = q * covariance;
  *sigma = (qc.cwiseProduct(q).rowwise().sum()).cwiseMax(0.0).cwiseSqrt();
}

FsfEstimate estimate_step_response(const Eigen::VectorXd& u, const Eigen::VectorXd& y,
                                   const FsfOptions& options) {
  options.validate();
  if (u.size() != y.size()) {
    throw InputError(fmt::format("input has {} samples but output has {}", u.size(), y.size()));
  }
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    if (!std::isfinite(u(k)) || !std::isfinite(y(k))) {
      throw InputError(fmt::format("sample {} (0-based) is not finite: u = {}, y = {}", k, u(k),
                                   y(k)));
    }
  }
  const int n_settle = options.settling_samples;
  const int n = options.num_frequencies;
  if (u.size() < options.min_samples()) {
    throw InputError(fmt::format(
        "record has {} samples; settling samples N = {} with n = {} frequencies needs at least "
        "{} (N + n + AR order + 1): record longer or N smaller",
        u.size(), n_settle, n, options.min_samples()));
  }

  FsfEstimate out;
  Eigen::MatrixXd phi = fsf_regressors(u, n_settle, n);
  if (options.start == FsfStartCondition::kDiscardTransient) {
    const Eigen::Index rows = u.size() - (n_settle - 1);
    const Eigen::MatrixXd kept = phi.bottomRows(rows);
    out.gls = solve_gls(kept, y.tail(rows), options.gls);
    out.regression_rows = static_cast<int>(rows);
  } else {
    out.gls = solve_gls(phi, y, options.gls);
    out.regression_rows = static_cast<int>(u.size());
  }

  const int samples = options.step_samples > 0 ? options.step_samples : n_settle;
  fsf_step_from_parameters(out.gls.theta, out.gls.covariance, n_settle, samples, &out.step,
                           &out.sigma);
  out.t = Eigen::VectorXd::LinSpaced(samples, 0.0, (samples - 1) * options.sample_time);
  out.lower = out.step - 2.0 * out.sigma;
  out.upper = out.step + 2.0 * out.sigma;

  const Eigen::VectorXd w = fsf_frequencies(n_settle, n);
  const Eigen::VectorXd& th = out.gls.theta;
  const Eigen::MatrixXd& cov = out.gls.covariance;
  for (int l = 0; l < w.size(); ++l) {
    FsfFrequencyPoint p;
    p.index = l;
    p.w_rad_per_sample = w(l);
    p.w_rad_s = w(l) / options.sample_time;
    if (l == 0) {
      p.value = {th(0), 0.0};
      p.covariance(0, 0) = cov(0, 0);
    } else {
      p.value = {th(2 * l - 1), th(2 * l)};
      p.covariance = cov.block<2, 2>(2 * l - 1, 2 * l - 1);
    }
    const Eigen::Vector2d g(p.value.real(), p.value.imag());
    p.magnitude = std::abs(p.value);
    p.phase_rad = std::arg(p.value);
    if (p.magnitude > 0.0) {
      p.magnitude_sigma = std::sqrt(std::max(0.0, g.dot(p.covariance * g))) / p.magnitude;
      const Eigen::Vector2d h = Eigen::Vector2d(-g(1), g(0)) / (p.magnitude * p.magnitude);
      p.phase_sigma_rad = std::sqrt(std::max(0.0, h.dot(p.covariance * h)));
    } else {
      p.magnitude_sigma = std::sqrt(p.covariance.trace());
      p.phase_sigma_rad = std::numeric_limits<double>::infinity();
    }
    out.frequency_points.push_back(p);
  }
  if (out.gls.theta(0) != 0.0) {
    out.metrics = step_metrics(out.t, out.step, out.gls.theta(0), options.metrics);
  } else {
    out.metrics_note = "G(0) = 0: rise, overshoot and settling are relative to it and undefined";
  }
  return out;
}

}  // namespace aerotune
