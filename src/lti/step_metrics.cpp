#include "aerotune/lti/step_metrics.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

void validate(const Eigen::Ref<const Eigen::VectorXd>& t,
              const Eigen::Ref<const Eigen::VectorXd>& y, double final_value,
              const StepMetricsOptions& options) {
  if (t.size() < 2) {
    throw InputError(fmt::format("step metrics: need at least 2 samples, got {}", t.size()));
  }
  if (y.size() != t.size()) {
    throw InputError(
        fmt::format("step metrics: {} response samples for {} times", y.size(), t.size()));
  }
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(y[k])) {
      throw InputError(
          fmt::format("step metrics: sample {} is not finite (t = {} s, y = {})", k, t[k], y[k]));
    }
    if (k > 0 && !(t[k] > t[k - 1])) {
      throw InputError(fmt::format(
          "step metrics: times must be strictly increasing (sample {} at {} s follows {} s)", k,
          t[k], t[k - 1]));
    }
  }
  if (!std::isfinite(final_value) || !std::isfinite(options.initial_value) ||
      final_value == options.initial_value) {
    throw InputError(fmt::format(
        "step metrics: final value {} must be finite and differ from the initial value {}",
        final_value, options.initial_value));
  }
  const bool fractions_ok =
      options.rise_low_fraction > 0.0 && options.rise_low_fraction < options.rise_high_fraction &&
      options.rise_high_fraction <= 1.0 && options.settling_band_fraction > 0.0 &&
      std::isfinite(options.settling_band_fraction);
  if (!fractions_ok) {
    throw InputError(fmt::format(
        "step metrics: need 0 < rise_low_fraction ({}) < rise_high_fraction ({}) <= 1 and "
        "settling_band_fraction ({}) > 0",
        options.rise_low_fraction, options.rise_high_fraction, options.settling_band_fraction));
  }
}

// Time at which the normalised response r first reaches `level` (linear
// interpolation between the samples around the crossing); +inf if never.
double first_reach(const Eigen::Ref<const Eigen::VectorXd>& t, const Eigen::VectorXd& r,
                   double level) {
  if (r[0] >= level) return t[0];
  for (Eigen::Index k = 1; k < r.size(); ++k) {
    if (r[k] >= level) {
      return t[k - 1] + (level - r[k - 1]) / (r[k] - r[k - 1]) * (t[k] - t[k - 1]);
    }
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

StepMetrics step_metrics(const Eigen::Ref<const Eigen::VectorXd>& t,
                         const Eigen::Ref<const Eigen::VectorXd>& y, double final_value,
                         const StepMetricsOptions& options) {
  validate(t, y, final_value, options);
  StepMetrics m;
  m.final_value = final_value;
  const double y0 = options.initial_value;
  const double step = final_value - y0;
  // Normalised response: 0 before the step, 1 at the final value, whatever the sign.
  const Eigen::VectorXd r = (y.array() - y0) / step;

  m.t90_s = first_reach(t, r, 0.9);
  const double t_low = first_reach(t, r, options.rise_low_fraction);
  const double t_high = first_reach(t, r, options.rise_high_fraction);
  m.rise_time_s = std::isinf(t_high) ? t_high : t_high - t_low;

  Eigen::Index peak = 0;
  r.maxCoeff(&peak);
  m.peak_value = y[peak];
  m.peak_time_s = t[peak];
  m.overshoot_pct = r[peak] > 1.0 ? 100.0 * (r[peak] - 1.0) : 0.0;

  // Settling: |r - 1| <= band after the last sample outside the band.
  const double band = options.settling_band_fraction;
  Eigen::Index last_outside = -1;
  for (Eigen::Index k = r.size() - 1; k >= 0; --k) {
    if (std::abs(r[k] - 1.0) > band) {
      last_outside = k;
      break;
    }
  }
  if (last_outside < 0) {
    m.settling_time_s = t[0];
  } else if (last_outside < r.size() - 1) {
    const Eigen::Index k = last_outside;
    const double edge = r[k] > 1.0 ? 1.0 + band : 1.0 - band;
    m.settling_time_s = t[k] + (edge - r[k]) / (r[k + 1] - r[k]) * (t[k + 1] - t[k]);
  }  // else: outside at the end of the record, settling_time_s stays +inf
  return m;
}

StepMetrics step_metrics(const Eigen::Ref<const Eigen::VectorXd>& t,
                         const Eigen::Ref<const Eigen::VectorXd>& y,
                         const Eigen::Ref<const Eigen::VectorXd>& actuator, double final_value,
                         const StepMetricsOptions& options) {
  if (actuator.size() != t.size()) {
    throw InputError(
        fmt::format("step metrics: {} actuator samples for {} times", actuator.size(), t.size()));
  }
  for (Eigen::Index k = 0; k < actuator.size(); ++k) {
    if (!std::isfinite(actuator[k])) {
      throw InputError(
          fmt::format("step metrics: actuator sample {} (t = {} s) is not finite", k, t[k]));
    }
  }
  StepMetrics m = step_metrics(t, y, final_value, options);
  Eigen::Index peak = 0;
  m.peak_actuator = actuator.cwiseAbs().maxCoeff(&peak);
  m.peak_actuator_time_s = t[peak];
  return m;
}

}  // namespace aerotune
