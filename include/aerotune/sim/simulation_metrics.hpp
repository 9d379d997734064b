// Metrics of a hybrid simulation run: how the manoeuvred axis's controlled
// variable follows the first step of its command (t90, overshoot, settling,
// through lti's step_metrics), how much of each actuator's range was used
// and for how long it was saturated, and how far the other axes were pushed
// (cross-coupling). No printing: the CLI and the sweep format the numbers.
//
// A time the record does not reach (never 90 %, never settled within the
// window) is +inf, never a made-up number; a quantity that is not defined
// (no saturation range known, no step in the command) is NaN.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/lti/step_metrics.hpp"
#include "aerotune/sim/hybrid_simulation.hpp"

namespace aerotune {

struct SimulationMetricsOptions {
  // Settling band half-width as a fraction of the first step's size
  // |to - from| (0.02 = 2 %), > 0.
  double settling_band_fraction = 0.02;
};

// The first step of a command that is held between rows (as the simulation's
// exogenous inputs are). The command before the first row is taken as 0 (the
// simulation starts from rest). The window runs from the first row where the
// command changes to the row where it next changes (included: the plant has
// not yet seen the new value there), or to the end of the record.
struct FirstStepMetrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  // False when the command never changes, or holds its first new value for
  // fewer than two rows (no step to measure, e.g. a ramp); `metrics` is then
  // default (times +inf, values NaN).
  bool found = false;
  double time_s = kNaN;  // when the command first changes (s)
  double end_s = kNaN;   // end of the window (s)
  double from = 0.0;     // command level before the step
  double to = kNaN;      // command level during the window
  // step_metrics of the response over the window, levels from `from` to
  // `to`; every time (t90, settling, peak) is measured from time_s.
  StepMetrics metrics;
};

// `t` strictly increasing, `command` and `response` one value per row.
// Throws InputError for mismatched sizes or a bad band.
FirstStepMetrics first_step_metrics(const Eigen::Ref<const Eigen::VectorXd>& t,
                                    const Eigen::Ref<const Eigen::VectorXd>& command,
                                    const Eigen::Ref<const Eigen::VectorXd>& response,
                                    const SimulationMetricsOptions& options = {});

// How one actuator was used. Fractions are of the range half-width around
// its centre: |u - (upper + lower) / 2| / ((upper - lower) / 2), so 1 is the
// limit whichever side.
struct ActuatorUse {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  // Peak fraction of the applied input (after saturation and any rate
  // limit), <= 1, and its first time (s).
  double peak_fraction = kNaN;
  double peak_time_s = kNaN;
  // Peak fraction of the command before saturation: > 1 when the controller
  // asked for more than the actuator has.
  double peak_command_fraction = kNaN;
  // Total time (s) the saturation was active: sum over rows i < last of
  // t[i+1] - t[i] where the command at row i is outside [lower, upper]
  // (exact for a command held between rows).
  double time_saturated_s = 0.0;
};

// Throws InputError for mismatched sizes or lower >= upper.
ActuatorUse actuator_use(const Eigen::Ref<const Eigen::VectorXd>& t,
                         const Eigen::Ref<const Eigen::VectorXd>& applied,
                         const Eigen::Ref<const Eigen::VectorXd>& command, double lower,
                         double upper);

struct ActuatorMetrics {
  std::string name;     // plant input (diagram.plant_inputs)
  std::string command;  // signal feeding its saturation block; "" when none drives it directly
  double lower = ActuatorUse::kNaN;  // saturation range (plant-input units); NaN when unknown
  double upper = ActuatorUse::kNaN;
  // Without a saturation block: fractions NaN, time_saturated_s 0.
  ActuatorUse use;
};

struct CouplingMetrics {
  std::string axis;        // another loop
  std::string controlled;  // its controlled variable
  // max |y(t) - y(0)| over the record (that variable's units) and its time (s).
  double peak = 0.0;
  double peak_time_s = 0.0;
};

struct SimulationMetrics {
  std::string axis;                        // the manoeuvred loop
  std::string command;                     // its command signal
  std::string controlled;                  // its controlled variable
  FirstStepMetrics step;                   // of `controlled` against `command`
  std::vector<ActuatorMetrics> actuators;  // one per diagram.plant_inputs entry
  // Index into `actuators` of the largest peak_fraction (ties: the larger
  // peak_command_fraction, then the first); -1 when no range is known.
  int largest_actuator = -1;
  // actuators[largest_actuator].use.peak_fraction, NaN when none.
  double peak_actuator = ActuatorUse::kNaN;
  std::vector<CouplingMetrics> coupling;  // every other loop, diagram order
};

// Metrics of run `result` of `architecture` for loop `axis`. The controlled
// variables are looked up among the plant outputs, then the recorded
// signals. Throws InputError for an unknown axis (with did-you-mean), or a
// command or controlled variable the result does not hold.
SimulationMetrics simulation_metrics(const Architecture& architecture,
                                     const HybridSimulationResult& result, const std::string& axis,
                                     const SimulationMetricsOptions& options = {});

}  // namespace aerotune
