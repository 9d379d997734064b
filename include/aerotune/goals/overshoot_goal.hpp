// Step overshoot (time domain), as systune's TuningGoal.Overshoot: per axis
// and model, y the axis's controlled variable after a unit step on its
// command at t = 0, y_inf its steady state C (I - A)^-1 B + D (the last
// simulated sample when the loop has no steady state),
//   overshoot = 100 (max_k y[k] / y_inf - 1)  (%),   value = overshoot / max_percent,
// over k = 0..N, N = round(horizon_s / Ts). A response without overshoot
// has a value <= 0. Pieces per axis: the `peaks` largest local maxima of
// y[k]. Gradients: exact (adjoint of each sample and of the steady state):
//   d value = 100 (y_inf dy_k - y_k dy_inf) / (y_inf^2 max_percent).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct OvershootGoalConfig {
  GoalCommon common;
  std::vector<std::string> axes;  // empty = every axis with a command and a controlled variable
  double max_percent = 10.0;      // allowed overshoot (%), > 0
  double horizon_s = 3.0;         // simulated time after the step (s), >= Ts
  int peaks = 2;                  // local maxima kept per axis and model, >= 1
};

std::unique_ptr<Goal> make_overshoot_goal(const OvershootGoalConfig& config,
                                          const Architecture& architecture);

}  // namespace aerotune
