// Actuator use (time domain): after a command step of a given size, the
// actuator command stays within a share of its range, the check that
// catches a derivative kick or an integrator driven into its limit. Per
// axis and model, u the axis's actuator command (the signal named in
// `signals`, else the axis's AxisSpec actuator; linear analysis takes the
// saturation as the identity, so this is the command the controller asks
// for) after a step of `step_size` on the axis's command at t = 0:
//   value = max_k |u[k]| / limit,   limit = fraction * (upper - lower) / 2,
// over k = 0..N, N = round(horizon_s / Ts); and, when max_total_variation
// is set, one more piece
//   TV / max_total_variation,   TV = sum_k |u[k+1] - u[k]|  (actuator units),
// the actuator travel the step costs (wear, heating, rate limits). Pieces
// per axis: the `peaks` largest local maxima of |u[k]| (and TV). Gradients:
// exact, by adjoint passes through the discrete closed loop (TV's as the
// functional sum_k sign(du_k) (u[k+1] - u[k])).
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct ActuatorUseGoalConfig {
  GoalCommon common;
  // Axes (by name); empty = every axis with a command and an actuator.
  std::vector<std::string> axes;
  // The measured command per axis (same length as the resolved axes), or
  // empty for each axis's actuator signal.
  std::vector<std::string> signals;
  double step_size = 1.0;        // command step (command units), finite, != 0
  double fraction = 1.0;         // allowed share of the actuator half-range, > 0
  double actuator_lower = -1.0;  // actuator range (actuator units), lower < upper
  double actuator_upper = 1.0;
  double horizon_s = 2.0;        // simulated time after the step (s), >= Ts
  // Bound on the total variation (actuator units, > 0); NaN: not checked.
  double max_total_variation = std::numeric_limits<double>::quiet_NaN();
  int peaks = 3;                 // local maxima kept per axis and model, >= 1
};

std::unique_ptr<Goal> make_actuator_use_goal(const ActuatorUseGoalConfig& config,
                                             const Architecture& architecture);

}  // namespace aerotune
