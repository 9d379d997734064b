// Disturbance rejection, as systune's Rejection: a disturbance entering at
// a named signal (an injection there, everything downstream sees the sum)
// is attenuated at each measured output below a profile:
//   value = max_w |T_{d -> y}(w)| / B(w)     per output and model,
// B the allowed gain, a bound profile of (Hz, dB) points joined on a
// log-frequency axis (bound_profile.hpp), e.g. a disturbance at the plant
// input reaching the controlled angle at most -20 dB below 1 Hz. The peaks
// are found and refined within each segment of the profile as the
// sensitivity goal's (frequency_peaks.hpp). Pieces per output: the `peaks`
// largest refined local maxima; gradients by the envelope theorem.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/bound_profile.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct RejectionGoalConfig {
  GoalCommon common;
  std::string disturbance;           // the signal where the disturbance enters (required)
  // Measured outputs; empty = every axis's controlled variable.
  std::vector<std::string> outputs;
  std::vector<BoundPoint> profile;   // the allowed |T| as (Hz, dB) points (required)
  int peaks = 3;                     // smooth pieces per output and model, >= 1
};

std::unique_ptr<Goal> make_rejection_goal(const RejectionGoalConfig& config,
                                          const Architecture& architecture);

}  // namespace aerotune
