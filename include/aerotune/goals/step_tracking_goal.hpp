// Step tracking (soft by default), in the style of systune's
// TuningGoal.StepTracking: per loop and model, after a unit step on the
// loop's command at t = 0,
//   gap   = ||y - y_ref||_2 / ||1 - y_ref||_2,   value = gap / target_gap,
// y the loop's AxisSpec controlled variable, y_ref its AxisSpec reference
// (the command filter's own output in the cascaded inner loop: the
// reference model is the command filter, the source's choice). The norms
// are over the samples k = 0..N, N = round(horizon_s / Ts) (both ends), so
// ||1 - y_ref|| measures how long the reference itself takes to settle and
// the gap is independent of the step size. A response equal to the
// reference has gap 0. One smooth piece per loop (at gap 0 the gradient is
// set to zero). Gradients: exact, one adjoint pass per loop and model
// through the discrete closed loop.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct StepTrackingGoalConfig {
  GoalCommon common{"", false, {}, ""};  // soft by default
  // Loops (by name); empty = every loop with a command, a controlled
  // variable and a reference.
  std::vector<std::string> axes;
  double horizon_s = 3.0;   // simulated time after the step (s), >= Ts
  double target_gap = 1.0;  // value = gap / target_gap (dimensionless), > 0
};

std::unique_ptr<Goal> make_step_tracking_goal(const StepTrackingGoalConfig& config,
                                              const Architecture& architecture);

}  // namespace aerotune
