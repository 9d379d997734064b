#include "aerotune/ident/relay.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/ident/describing_function.hpp"
#include "aerotune/ident/noise.hpp"

namespace aerotune {

const char* to_string(RelayPath path) {
  switch (path) {
    case RelayPath::kRelay: return "relay";
    case RelayPath::kIntegratorRelay: return "integrator";
  }
  return "unknown";
}

void RelayOptions::validate() const {
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!(amplitude > 0.0) || !std::isfinite(amplitude)) {
    throw InputError(fmt::format("relay amplitude d = {}: must be finite and > 0", amplitude));
  }
  if (!finite_nonneg(hysteresis)) {
    throw InputError(fmt::format("relay hysteresis eps = {}: must be finite and >= 0", hysteresis));
  }
  if (!finite_nonneg(integrator_hysteresis)) {
    throw InputError(fmt::format("integrator hysteresis = {}: must be finite and >= 0",
                                 integrator_hysteresis));
  }
  if (schedule.empty()) throw InputError("relay schedule: needs at least one segment");
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    if (!(schedule[i].duration_s > 0.0) || !std::isfinite(schedule[i].duration_s)) {
      throw InputError(fmt::format("relay schedule segment {}: duration {} s must be finite and > 0",
                                   i + 1, schedule[i].duration_s));
    }
  }
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
    throw InputError(fmt::format("relay duration = {} s: must be finite and > 0", duration_s));
  }
  if (decision_delay_samples < 0) {
    throw InputError(fmt::format("relay decision delay = {} samples: must be >= 0",
                                 decision_delay_samples));
  }
  if (!finite_nonneg(noise_std)) {
    throw InputError(fmt::format("noise std = {}: must be finite and >= 0", noise_std));
  }
  if (!finite_nonneg(disturbance_std)) {
    throw InputError(fmt::format("disturbance std = {}: must be finite and >= 0", disturbance_std));
  }
  if (!(std::abs(disturbance_pole) < 1.0)) {
    throw InputError(fmt::format("disturbance pole a = {}: must satisfy |a| < 1 (stationary AR(1))",
                                 disturbance_pole));
  }
  if (skip_periods < 0) {
    throw InputError(fmt::format("skip periods = {}: must be >= 0", skip_periods));
  }
}

namespace {

// Frequency and amplitude of the oscillation in samples [begin, end).
void observe(const RelayExperiment& e, Eigen::Index begin, Eigen::Index end, int skip,
             RelayOscillation& seg) {
  std::vector<Eigen::Index> rising;
  for (Eigen::Index k = std::max<Eigen::Index>(begin, 1); k < end; ++k) {
    if (e.u(k - 1) < 0.0 && e.u(k) > 0.0) rising.push_back(k);
  }
  const int have = static_cast<int>(rising.size()) - skip;
  if (have < 2) {
    seg.note = fmt::format("{} rising relay switches in the segment, {} needed ({} skipped + 2)",
                           rising.size(), skip + 2, skip);
    return;
  }
  const Eigen::Index first = rising[skip];
  const Eigen::Index last = rising.back();
  seg.observed = true;
  seg.periods = have - 1;
  seg.frequency_rad_s = kTwoPi * seg.periods /
                        (static_cast<double>(last - first) * e.sample_time);
  const auto window = e.y.segment(first, last - first);
  seg.amplitude = 0.5 * (window.maxCoeff() - window.minCoeff());
  seg.offset = window.mean();
}

}  // namespace

RelayExperiment run_relay_experiment(const StateSpace& closed_loop, const RelayChannels& channels,
                                     const RelayOptions& options) {
  options.validate();
  if (!closed_loop.is_discrete()) {
    throw InputError("relay experiment: the closed loop is continuous; discretise it first");
  }
  const int nu = closed_loop.num_inputs();
  if (channels.setpoint_input < 0 || channels.setpoint_input >= nu) {
    throw InputError(fmt::format("relay experiment: set-point input {} outside the loop's {} "
                                 "inputs", channels.setpoint_input, nu));
  }
  if (channels.output < 0 || channels.output >= closed_loop.num_outputs()) {
    throw InputError(fmt::format("relay experiment: output {} outside the loop's {} outputs",
                                 channels.output, closed_loop.num_outputs()));
  }
  const bool dist_in = channels.disturbance_input >= 0;
  if (dist_in && (channels.disturbance_input >= nu ||
                  channels.disturbance_input == channels.setpoint_input)) {
    throw InputError(fmt::format("relay experiment: disturbance input {} must be one of the "
                                 "loop's {} inputs other than the set point",
                                 channels.disturbance_input, nu));
  }
  const int r_in = channels.setpoint_input;
  const int y_out = channels.output;
  const double d_feedthrough = closed_loop.d()(y_out, r_in);
  if (options.decision_delay_samples == 0 && d_feedthrough != 0.0) {
    throw InputError("relay experiment: decision delay 0 needs a loop without direct "
                     "feedthrough from the set point to the output (D != 0 here)");
  }

  const double ts = closed_loop.sample_time();
  const Eigen::Index steps = static_cast<Eigen::Index>(std::llround(options.duration_s / ts));
  if (steps < 2) {
    throw InputError(fmt::format("relay experiment: duration {} s is under two samples of {} s",
                                 options.duration_s, ts));
  }
  RelayExperiment e;
  e.sample_time = ts;
  e.t = Eigen::VectorXd::LinSpaced(steps, 0.0, static_cast<double>(steps - 1) * ts);
  e.u.resize(steps);
  e.y.resize(steps);
  e.y_clean.resize(steps);

  // Segment boundaries in samples: cycle through the schedule.
  struct Span { RelayPath path; Eigen::Index begin, end; };
  std::vector<Span> spans;
  {
    double t_acc = 0.0;
    Eigen::Index begin = 0;
    for (std::size_t i = 0; begin < steps; i = (i + 1) % options.schedule.size()) {
      t_acc += options.schedule[i].duration_s;
      Eigen::Index end = std::min<Eigen::Index>(steps, std::llround(t_acc / ts));
      if (end <= begin) continue;  // shorter than a sample after rounding
      spans.push_back({options.schedule[i].path, begin, end});
      begin = end;
    }
  }

  const Eigen::MatrixXd& a = closed_loop.a();
  const Eigen::VectorXd b_r = closed_loop.b().col(r_in);
  const Eigen::RowVectorXd c_y = closed_loop.c().row(y_out);
  const Eigen::VectorXd b_d =
      dist_in ? Eigen::VectorXd(closed_loop.b().col(channels.disturbance_input))
              : Eigen::VectorXd::Zero(a.rows());
  const double d_d = dist_in ? closed_loop.d()(y_out, channels.disturbance_input) : 0.0;

  GaussianNoise noise(options.seed);
  Ar1Disturbance disturbance(options.disturbance_std, options.disturbance_pole,
                             options.seed ^ 0x9E3779B97F4A7C15ull);
  const bool has_noise = options.noise_std > 0.0;
  const bool has_dist = options.disturbance_std > 0.0;

  Eigen::VectorXd x = Eigen::VectorXd::Zero(a.rows());
  Eigen::VectorXd x_next(a.rows());
  double relay = options.amplitude;  // current relay output, +d to start
  double integral = 0.0;
  const int delay = options.decision_delay_samples;
  std::size_t span = 0;
  for (Eigen::Index k = 0; k < steps; ++k) {
    while (k >= spans[span].end) ++span;
    const RelayPath path = spans[span].path;
    if (k == spans[span].begin) integral = 0.0;
    const double v = has_dist ? disturbance.next() : 0.0;
    const double n = has_noise ? options.noise_std * noise.next() : 0.0;
    const double y_free = c_y.dot(x) + d_d * v;  // output before this sample's set point
    // Relay decision from the measurement `delay` samples back (0 before the start).
    double y_seen = 0.0;
    if (delay == 0) {
      y_seen = y_free + (dist_in ? 0.0 : v) + n;
    } else if (k - delay >= 0) {
      y_seen = e.y(k - delay);
    }
    const double err = -y_seen;
    if (path == RelayPath::kRelay) {
      if (relay > 0.0 && err < -options.hysteresis) relay = -options.amplitude;
      else if (relay < 0.0 && err > options.hysteresis) relay = options.amplitude;
    } else {
      integral += ts * err;
      if (relay > 0.0 && integral < -options.integrator_hysteresis) relay = -options.amplitude;
      else if (relay < 0.0 && integral > options.integrator_hysteresis) relay = options.amplitude;
    }
    e.u(k) = relay;
    e.y_clean(k) = y_free + d_feedthrough * relay;
    e.y(k) = e.y_clean(k) + (dist_in ? 0.0 : v) + n;
    x_next.noalias() = a * x;
    x_next += b_r * relay;
    if (dist_in) x_next += b_d * v;
    x.swap(x_next);
  }

  RelayPrediction predictions[2];
  bool predicted[2] = {false, false};
  for (const Span& s : spans) {
    RelayOscillation seg;
    seg.path = s.path;
    seg.start_s = static_cast<double>(s.begin) * ts;
    seg.end_s = static_cast<double>(s.end) * ts;
    observe(e, s.begin, s.end, options.skip_periods, seg);
    const int which = s.path == RelayPath::kRelay ? 0 : 1;
    if (!predicted[which]) {
      predictions[which] = predict_relay_oscillation(closed_loop, r_in, y_out, s.path, options);
      predicted[which] = true;
    }
    seg.predicted = predictions[which];
    e.segments.push_back(seg);
  }
  return e;
}

}  // namespace aerotune
