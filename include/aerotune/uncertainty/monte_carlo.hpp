// Monte Carlo analysis of a design on a spec's uncertain models: every
// uncertain parameter drawn (lti/model_parameter.hpp), then on each sample
// every spec goal, the margins at every analysis point and the command-step
// metrics of every axis, by the code paths `analyze` reports with. Samples
// run on a thread pool; each is computed alone from its own stream, so the
// result does not depend on the thread count (bitwise).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "aerotune/problem/tuning_spec.hpp"

namespace aerotune {

struct MonteCarloOptions {
  // Samples per uncertain model (>= 1).
  int samples = 1000;
  // Sample k (1-based) of uncertain model u is stream (u * samples + k) of
  // this seed (core/random.hpp).
  std::uint64_t seed = 1;
  // Worker threads; 0 = every hardware thread. Never changes the result.
  int threads = 0;
  // Called (serialised, from a worker) after each sample with (done, total).
  std::function<void(int, int)> progress;
};

bool validate(const MonteCarloOptions& options, std::string* message);

// One sample: a model of the spec at drawn parameter values.
struct MonteCarloSample {
  int index = 0;           // 1-based within its model
  int model = 0;           // index into the spec's models (the uncertain one sampled)
  Eigen::VectorXd values;  // that model's parameters (every one, declaration order)
  bool stable = false;     // the closed loop's poles all inside the unit circle
  // Per spec goal: its value on this sample (<= 1 met); NaN where the goal
  // does not apply to the model.
  std::vector<double> goal_values;
  // Per (analysis point): disk margin alpha, classical gain margin (dB,
  // the smaller of up and down) and phase margin (deg); NaN when unstable.
  std::vector<double> disk_margin, gain_margin_db, phase_margin_deg;
  // Per axis: t90 (s), overshoot (%) and peak actuator of a unit command
  // step; NaN when the step diverges.
  std::vector<double> t90_s, overshoot_pct, peak_actuator;
  double worst_hard = -std::numeric_limits<double>::infinity();  // largest hard goal value
  int worst_hard_goal = -1;                                     // its goal index
};

// Percentiles of one quantity over the samples where it is a number
// (linear interpolation between order statistics, as numpy's default).
struct Distribution {
  int count = 0;  // samples with a number
  double min = std::numeric_limits<double>::quiet_NaN();
  double p1 = min, p5 = min, p50 = min, p95 = min, p99 = min, max = min;
};
Distribution distribution_of(std::vector<double> values);

struct MonteCarloGoal {
  std::string name, kind;
  bool hard = false;
  int applied = 0;        // samples it applies to
  int met = 0;            // of those, value <= 1 + feasibility tolerance
  double share_met = std::numeric_limits<double>::quiet_NaN();  // met / applied
  Distribution values;
  int worst_sample = -1;  // index into samples of its largest value
};

struct MonteCarloResult {
  std::vector<MonteCarloSample> samples;  // model-major, then index
  std::vector<std::string> points;        // analysis points, as the sample vectors
  std::vector<std::string> axes;
  std::vector<MonteCarloGoal> goals;      // per spec goal
  // Per analysis point / axis: the distributions over the samples.
  std::vector<Distribution> disk_margin, gain_margin_db, phase_margin_deg;
  std::vector<Distribution> t90_s, overshoot_pct, peak_actuator;
  int unstable = 0;         // samples whose closed loop is unstable
  int worst_sample = -1;    // the sample with the largest hard goal value
  int threads = 0;
  double time_s = 0.0;
};

// The spec's models with uncertain parameters (not themselves samples of a
// spec entry); InputError when there is none.
std::vector<int> uncertain_models(const TuningSpec& spec);

// Runs the analysis at the architecture parameter values `parameters`
// (every parameter of build_architecture(spec), e.g. a gains file
// applied). InputError for invalid options or a spec without uncertain
// parameters; an unstable sample is counted, not an error.
MonteCarloResult run_monte_carlo(const TuningSpec& spec, const Eigen::VectorXd& parameters,
                                 const MonteCarloOptions& options);

}  // namespace aerotune
