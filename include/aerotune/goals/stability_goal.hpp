// The implicit hard goal: every model's closed loop stable, with every
// pole decaying at least at min_decay (1/s). Per pole (one per conjugate
// pair) of the full closed loop, s = log(z) / Ts:
//   value = 1 + (Re s + min_decay) / decay_scale,
// so value <= 1 exactly when -Re s >= min_decay (|z| <= exp(-min_decay Ts)),
// and an unstable pole (Re s > 0) has value > 1 + min_decay / decay_scale.
// The default min_decay is 0.01 1/s. Pieces per model: the `poles`
// slowest poles. Gradients by eigenvalue perturbation (simple eigenvalues).
#pragma once

#include <memory>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct StabilityGoalConfig {
  GoalCommon common{"stability", true, {}, ""};
  double min_decay = 0.01;   // required decay rate -Re s of every pole (1/s), finite
  double decay_scale = 1.0;  // value scale (1/s), > 0
  int poles = 3;             // pieces per model (slowest poles), >= 1
};

std::unique_ptr<Goal> make_stability_goal(const StabilityGoalConfig& config,
                                          const Architecture& architecture);

}  // namespace aerotune
