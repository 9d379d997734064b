// Loop-gain goals at analysis points, as systune's MinLoopGain,
// MaxLoopGain and LoopShape, and posed as systune poses them: on the
// sensitivity S = 1/(1 + L) and the complementary sensitivity T = 1 - S of
// the loop broken at the point, which stay bounded where L does not:
//   min_loop_gain:  value = max_w |S(w)| G(w)   where G > 0 dB,
//                   met => |1 + L| >= G, so |L| >= G - 1 (|L| ~ G where G >> 1);
//   max_loop_gain:  value = max_w |T(w)| / G(w) where G < 0 dB,
//                   met => |L/(1 + L)| <= G, so |L| <= G/(1 - G) (~ G where G << 1);
//   loop_shape:     both, G the target loop shape: min_loop_gain's pieces
//                   below its 0 dB crossover, max_loop_gain's above.
// G a profile of (Hz, dB) points joined on a log-frequency axis
// (bound_profile.hpp). The band where G is above (below) 0 dB ends (starts)
// where the profile first (last) crosses 0 dB. Pieces per point: the
// `peaks` largest refined local maxima (loop_shape: twice that); gradients
// by the envelope theorem (frequency_peaks.hpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/bound_profile.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct LoopGainGoalFields {
  GoalCommon common;
  // Analysis-point signals; empty = every entry of the diagram's analysis_points.
  std::vector<std::string> points;
  std::vector<BoundPoint> profile;  // G as (Hz, dB) points (required)
  int peaks = 3;                    // smooth pieces per point, model and side, >= 1
};

// Distinct types: a goal's kind is its configuration's type.
struct MinLoopGainGoalConfig : LoopGainGoalFields {};
struct MaxLoopGainGoalConfig : LoopGainGoalFields {};
struct LoopShapeGoalConfig : LoopGainGoalFields {};

std::unique_ptr<Goal> make_min_loop_gain_goal(const MinLoopGainGoalConfig& config,
                                              const Architecture& architecture);
std::unique_ptr<Goal> make_max_loop_gain_goal(const MaxLoopGainGoalConfig& config,
                                              const Architecture& architecture);
std::unique_ptr<Goal> make_loop_shape_goal(const LoopShapeGoalConfig& config,
                                           const Architecture& architecture);

// The 0 dB crossings of a profile (Hz): the first where it passes from
// above 0 dB to at or below (infinity if none), and the last where it passes
// from at or above to below (0 if none), on the log-frequency line between
// points.
double first_fall_through_0db_hz(const BoundProfile& profile);
double last_fall_through_0db_hz(const BoundProfile& profile);

}  // namespace aerotune
