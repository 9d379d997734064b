// Feedforward authority (time domain): the feedforward part of the actuator
// command, for a command step, stays within a share of the actuator range.
// Per loop and model, with u_ff the loop's AxisSpec feedforward_output (in
// controller units, before the notch; the axis sign does not change |u_ff|)
// after a step of `step_size` on the loop's command at t = 0:
//   value = max_k |u_ff[k]| / limit,   limit = fraction * (upper - lower) / 2,
// over the samples k = 0..N, N = round(horizon_s / Ts), and, when
// include_final_value, the steady state |u_ff[inf]| too (the limit of a
// stable closed loop, C (I - A)^-1 B + D), so a slowly rising feedforward
// is bounded for all time, not only within the horizon. E.g. a 1-unit
// step, range [-1, 1] and fraction 0.3 ask for |u_ff| <= 0.3.
// Pieces per loop: the `peaks` largest local maxima of |u_ff[k]| over k
// (a sample not below its neighbours; each is smooth while it stays the
// local maximum), then the steady state. Gradients: exact, by the adjoint of
// each sample through the discrete closed loop.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct FeedforwardAuthorityGoalConfig {
  GoalCommon common;
  // Loops (by name) whose feedforward is bounded; empty = every loop with a
  // command and a feedforward_output.
  std::vector<std::string> axes;
  double step_size = 1.0;        // command step (command units), finite, != 0
  double fraction = 0.3;         // allowed share of the actuator half-range, > 0
  double actuator_lower = -1.0;  // actuator range (controller units), lower < upper
  double actuator_upper = 1.0;
  double horizon_s = 3.0;            // simulated time after the step (s), >= Ts
  bool include_final_value = true;   // the steady state as one more piece
  int peaks = 3;                     // local maxima kept per loop and model, >= 1
};

std::unique_ptr<Goal> make_feedforward_authority_goal(const FeedforwardAuthorityGoalConfig& config,
                                                      const Architecture& architecture);

}  // namespace aerotune
