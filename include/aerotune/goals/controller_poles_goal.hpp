// Poles of the tunable controller blocks inside a region, as systune's
// ControllerPoles: each named block's own poles (the eigenvalues z of its
// discrete A, mapped to s = log(z)/Ts) are measured as in poles_goal.hpp:
//   decay:      1 + (Re s + min_decay) / decay_scale  (<= 1: -Re s >= min_decay; 0 = stable)
//   damping:    1 + (min_damping - zeta),  zeta = -Re s / |s|
//   frequency:  |s| / max_frequency_rad_s
// so a tuned tunable_tf or tunable_ss stays stable, slow enough and damped.
// An integrator's pole z = 1 (s = 0) has decay value exactly 1 with the
// default min_decay 0: met. The blocks are the named ones, or every block
// whose A depends on a tunable parameter. The value does not depend on the
// model (the controller is shared); it is reported on each. Pieces per
// model: the `poles` largest values of each enabled measure. Gradients by
// eigenvalue perturbation z' = w^H A' v / (w^H v) on each block's own
// exact dA (zero at a repeated eigenvalue).
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct ControllerPolesGoalConfig {
  GoalCommon common;
  std::vector<std::string> blocks;  // block names; empty = every block with a tunable A
  double min_decay = 0.0;           // 1/s, finite (NaN: not checked)
  double min_damping = std::numeric_limits<double>::quiet_NaN();          // in [-1, 1]
  double max_frequency_rad_s = std::numeric_limits<double>::quiet_NaN();  // rad/s, > 0
  double decay_scale = 1.0;  // 1/s, > 0
  int poles = 2;             // pieces per enabled measure and model, >= 1
};

std::unique_ptr<Goal> make_controller_poles_goal(const ControllerPolesGoalConfig& config,
                                                 const Architecture& architecture);

}  // namespace aerotune
