// Stability margins at analysis points, loop at a time (every other loop
// closed), on every model the goal names.
//
// Disk method (default): the disk size that
// guarantees the required margins,
//   alpha = max(2 (g - 1)/(g + 1), 2 tan(PM/2)),   g = 10^(GM/20)
// (6 dB and 45 deg give 0.8284), and per point
//   value = alpha * max_w |S(w) - 1/2|,
// S the sensitivity at the point (the injection -> same signal transfer).
// value <= 1 exactly when the symmetric disk margin 1/max|S - 1/2| is at
// least alpha, which guarantees both margins, simultaneously, up and down.
// Pieces per point: the `peaks` largest refined local maxima of
// alpha |S - 1/2| over the grid (see frequency_peaks.hpp).
//
// Classical method: the classical margins at every crossover, as
// lti/margins.hpp computes them (L = 1/S - 1 at the point):
//   value = max( max_i GMreq / |GM_i|,  max_j PMreq / |PM_j| ),
// GM_i (dB) at every phase crossover (up or down: a gain change of |GM_i| dB
// either way destabilises), PM_j (deg) at every gain crossover (a lag or a
// lead of |PM_j|). value <= 1 exactly when the nearest gain margin is at
// least GMreq dB and the smallest phase margin at least PMreq deg. No
// crossover: that term is 0 (an infinite margin). A requirement of 0 drops
// its terms. Pieces per point: the `peaks` largest terms. Each term's
// gradient follows its crossover as it moves (implicit function theorem on
// |L| = 1 or Im log L = -pi, d/dw of L by a central difference in w);
// crossovers at the band edges (w = 0, Nyquist) do not move.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

enum class MarginsMethod {
  kDisk,       // alpha * max |S - 1/2|
  kClassical,  // max(GMreq / |GM|, PMreq / |PM|) over the crossovers
};

struct MarginsGoalConfig {
  GoalCommon common;
  // Analysis-point signals (loop-break points, e.g. "dlat"); empty = every
  // entry of the diagram's analysis_points.
  std::vector<std::string> points;
  double gain_margin_db = 6.0;     // required gain margin (dB), >= 0
  double phase_margin_deg = 45.0;  // required phase margin (deg), in [0, 90) for disk, [0, 180) classical
  MarginsMethod method = MarginsMethod::kDisk;
  int peaks = 3;  // smooth pieces per point and model, >= 1
};

// Throws InputError (prefixed with config.common.location) for unknown
// points or models, bad requirements or piece counts.
std::unique_ptr<Goal> make_margins_goal(const MarginsGoalConfig& config,
                                        const Architecture& architecture);

}  // namespace aerotune
