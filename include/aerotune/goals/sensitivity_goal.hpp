// Sensitivity at analysis points, loop at a time: per point and model
//   value = max_w |S(w)| / B(w),
// B a bound profile (bound_profile.hpp): points (Hz, dB) joined on a
// log-frequency axis, or the short form "|S| <= peak_db everywhere, and
// <= low_db at and below low_frequency_hz" (e.g. 5 dB, and -21.2 dB at
// and below 0.05 Hz). A step in the bound is a breakpoint:
// peaks are found and refined within each segment of the profile, and the
// segment ends count as candidate peaks with the segment's own (one-sided)
// bound, so at a step frequency the tighter side holds. Pieces per point:
// the `peaks` largest refined local maxima.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/bound_profile.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct SensitivityGoalConfig {
  GoalCommon common;
  // Analysis-point signals; empty = every entry of the diagram's analysis_points.
  std::vector<std::string> points;
  // The bound as (Hz, dB) points; when non-empty the short form below is not used.
  std::vector<BoundPoint> profile;
  // Short form: |S| <= peak_db (dB) at every frequency ...
  double peak_db = 6.0;
  // ... and <= low_db (dB) at and below low_frequency_hz (Hz). NaN (either):
  // no low-frequency bound.
  double low_db = std::numeric_limits<double>::quiet_NaN();
  double low_frequency_hz = std::numeric_limits<double>::quiet_NaN();
  int peaks = 3;  // smooth pieces per point and model, >= 1
};

// The profile a config describes (its points, or the short form).
// Throws InputError prefixed with config.common.location.
BoundProfile sensitivity_bound(const SensitivityGoalConfig& config);

std::unique_ptr<Goal> make_sensitivity_goal(const SensitivityGoalConfig& config,
                                            const Architecture& architecture);

}  // namespace aerotune
