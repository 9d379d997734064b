// Hybrid (sampled-data) simulation: the continuous-time plant integrated by
// SUNDIALS CVODE between controller samples, the engine's DiscreteController
// stepped at its own rate with a zero-order hold on its outputs. Actuator
// saturation and back-calculation anti-windup act inside the controller.
//
// Timeline of sample k (t_k = k Ts):
//   1. measure y(t_k) from the plant state x(t_k);
//   2. step the controller with the exogenous inputs of sample k -> u_k
//      (after saturation), then apply the optional rate limit (below);
//   3. hold u_k and integrate the plant from t_k to t_{k+1} (CVODE is
//      re-initialised at every sample because u jumps there).
// A plant that is already discrete (sample time Ts) is stepped exactly.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune {

struct HybridSimulationOptions {
  // CVODE relative tolerance (dimensionless), > 0.
  double rtol = 1e-8;
  // CVODE absolute tolerance on every plant state (state units), > 0.
  double atol = 1e-10;
  // Output rows per controller sample: rows at t_k + j Ts / P, j = 0..P-1
  // (P = 1: samples only), >= 1. Between samples the controller signals
  // (exogenous inputs, commands, actuators, integrator states) are the held
  // sample values; only the plant outputs move.
  int points_per_sample = 10;
  // Simulated time (s), >= 0. 0: one sample per row of the exogenous input
  // sequence. Otherwise floor(duration / Ts) + 1 samples; samples beyond the
  // sequence hold its last row.
  double duration = 0.0;
  // Actuator rate limit (plant-input units per second), one per
  // diagram.plant_inputs entry, or empty for none; +inf disables one entry.
  // It acts after the controller's saturation, on the held value:
  // |u_k - u_{k-1}| <= rate Ts (u_{-1} = 0). The controller's anti-windup does
  // not see it (it sees only the saturation excess).
  std::vector<double> actuator_rate_limit;
  // CVODE step budget per sample interval, > 0.
  long max_steps_per_sample = 100000;
  // Diagram signals to record by name (e.g. a loop's command-filter outputs),
  // each the value the controller computed at the sample, held in between.
  // An unknown name is an InputError with did-you-mean.
  std::vector<std::string> record_signals;
  // A plant state, controller state or actuator command larger in
  // magnitude than this (its own units) ends the run:
  // the closed loop diverges (an unstable design is reported, not an
  // error). So does a CVODE failure once a state has grown past
  // divergence_limit * 1e-6 or is not finite. > 0.
  double divergence_limit = 1e9;

  // Throws InputError naming the offending field.
  void validate() const;
};

// Every matrix has one row per output time (rows of `t`) and one column per
// name in the matching *_names vector.
struct HybridSimulationResult {
  Eigen::VectorXd t;  // output times (s); row k * points_per_sample is sample k
  int points_per_sample = 1;
  double sample_time = 0.0;  // Ts (s)

  Eigen::MatrixXd exogenous;  // diagram.inputs, held over the sample
  std::vector<std::string> exogenous_names;
  Eigen::MatrixXd outputs;  // every output of the plant model, y = C x + D u
  std::vector<std::string> output_names;
  // Actuator commands before saturation: the signal feeding each saturation
  // block (diagram order), named by that signal.
  Eigen::MatrixXd commands;
  std::vector<std::string> command_names;
  // Plant inputs as applied (after saturation and rate limit), diagram.plant_inputs.
  Eigen::MatrixXd actuators;
  std::vector<std::string> actuator_names;
  // States of the PID/PI blocks at the sample (before that sample's update),
  // named "<block>.<state>".
  Eigen::MatrixXd integrators;
  std::vector<std::string> integrator_names;
  // The options' record_signals, in that order, held over the sample.
  Eigen::MatrixXd signals;
  std::vector<std::string> signal_names;

  long cvode_steps = 0;  // CVODE internal steps in total (0 for a discrete plant)

  // The run ended early because the closed loop diverged: the rows hold the
  // samples up to the last one whose state was still finite and within the
  // limit; `diverged_at_s` is when the limit was crossed, and the note says
  // how. False for a complete run.
  bool diverged = false;
  double diverged_at_s = std::numeric_limits<double>::quiet_NaN();
  std::string divergence_note;

  int num_samples() const;
  // Rows of the sample instants only.
  Eigen::MatrixXd at_samples(const Eigen::MatrixXd& m) const;
};

// Simulates model `model` of `architecture` (current parameter values) from
// rest for the exogenous input sequence `exogenous` (samples x
// diagram.inputs, the value of sample k). Throws InputError for bad options,
// a wrong column count or an unknown model, NumericalError when CVODE fails
// (with its flag and the time reached) while the state is still moderate;
// a diverging closed loop ends the run with `diverged` set instead.
HybridSimulationResult simulate_hybrid(const Architecture& architecture, int model,
                                       const Eigen::MatrixXd& exogenous,
                                       const HybridSimulationOptions& options = {});

}  // namespace aerotune
