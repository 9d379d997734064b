// Gain between two named signals: per signal pair and model
//   value = max_w |H(w)| / bound,   bound = 10^(bound_db / 20),
// H the closed-loop transfer from an injection at `from` to the measured
// `to` (every loop closed; see Architecture). A feedforward bound (max
// |FF| <= 29.5 dB, say) is this goal on each axis's AxisSpec
// feedforward_input -> feedforward_output (the default pairs).
// Pieces per pair: the `peaks` largest refined local maxima over the grid.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct GainPair {
  std::string from;  // input signal (exogenous input or injection point)
  std::string to;    // measured signal
};

struct GainGoalConfig {
  GoalCommon common;
  // Signal pairs bounded. When empty: each loop in `loops` (every loop with a
  // feedforward path when `loops` is empty too) contributes its
  // feedforward_input -> feedforward_output.
  std::vector<GainPair> pairs;
  std::vector<std::string> axes;
  double bound_db = 0.0;  // max |H| bound (dB), finite
  int peaks = 3;          // smooth pieces per pair and model, >= 1
};

std::unique_ptr<Goal> make_gain_goal(const GainGoalConfig& config, const Architecture& architecture);

}  // namespace aerotune
