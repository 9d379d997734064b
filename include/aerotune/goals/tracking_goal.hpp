// Tracking in the frequency domain, as systune's Tracking with a reference
// model: per axis, the closed loop from its command to its controlled
// variable follows the reference model (the axis's reference signal, the
// command filter's output), and the tracking error relative to the command,
//   value = max_w |T_{cmd -> y}(w) - T_{cmd -> ref}(w)| / E(w),
// stays within E, a profile of (Hz, dB) points joined on a log-frequency
// axis (bound_profile.hpp) or the flat short form `max_error` (a fraction
// of the command). Unlike step_tracking (a time-domain gap), it bounds the
// error at every frequency: E small at low frequency asks for accuracy
// there, larger above the bandwidth. Pieces per axis: the `peaks` largest
// refined local maxima; gradients by the envelope theorem, the reference's
// own derivative included (a tunable command filter).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/bound_profile.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct TrackingGoalConfig {
  GoalCommon common{"", false, {}, ""};  // soft by default, as step_tracking
  // Axes with a command, controlled variable and reference; empty = every such axis.
  std::vector<std::string> axes;
  std::vector<BoundPoint> profile;  // E as (Hz, dB) points; when non-empty max_error is not used
  double max_error = 0.1;           // flat E (fraction of the command, > 0) without a profile
  int peaks = 3;                    // smooth pieces per axis and model, >= 1
};

std::unique_ptr<Goal> make_tracking_goal(const TrackingGoalConfig& config,
                                         const Architecture& architecture);

}  // namespace aerotune
