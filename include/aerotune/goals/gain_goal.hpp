// Gain between two named signals: per signal pair and model
//   value = max_w |H(w)| / bound,   bound = 10^(bound_db / 20),
// H the closed-loop transfer from an injection at `from` to the measured
// `to` (every loop closed; see Architecture). A feedforward bound (max
// |FF| <= 29.5 dB, say) is this goal on each axis's AxisSpec
// feedforward_input -> feedforward_output (the default pairs).
// Pieces per pair: the `peaks` largest refined local maxima over the grid.
//
// Between signal vectors (`inputs`, `outputs`): the largest singular value
// of the transfer matrix T from the inputs to the outputs, with optional
// scalar frequency weights on either side (a weighted gain, systune's
// WeightedGain with W = w(s) I):
//   value = ||W_out T W_in||_inf / bound
//         = max_w |w_out(e^{jw Ts})| |w_in(e^{jw Ts})| sigma_max(T(e^{jw Ts})) / bound,
// the weights continuous transfer functions discretised by Tustin. The
// value is the true H-infinity norm, not a grid maximum: the grid is the
// context's with 0 Hz and Nyquist added, its largest local peaks refined,
// and the peak confirmed by the exact level-set method of lti/hinf_norm.hpp
// on the closed loop's realisation, which finds a peak between grid points
// or below the lowest one. Pieces per model: `peaks`, the exact peak first,
// then the next largest refined local peaks. Gradient at a piece's
// frequency w (envelope theorem), u, v the top singular vectors of T:
//   d sigma_max / dp = Re(u^H (dT/dp) v),
// dT/dp from the closed loop's exact realisation derivatives.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct GainPair {
  std::string from;  // input signal (exogenous input or injection point)
  std::string to;    // measured signal
};

// A SISO continuous transfer function num(s)/den(s), descending powers.
struct WeightFunction {
  std::vector<double> num, den;
};

struct GainGoalConfig {
  GoalCommon common;
  // Signal pairs bounded. When empty: each loop in `loops` (every loop with a
  // feedforward path when `loops` is empty too) contributes its
  // feedforward_input -> feedforward_output.
  std::vector<GainPair> pairs;
  std::vector<std::string> axes;
  // The vector form: T from `inputs` to `outputs` (signal names, each list
  // non-empty; not with pairs or axes), weighted by the optional weights.
  std::vector<std::string> inputs, outputs;
  std::optional<WeightFunction> input_weight, output_weight;
  double bound_db = 0.0;  // max |H| bound (dB), finite
  int peaks = 3;          // smooth pieces per pair and model, >= 1
};

std::unique_ptr<Goal> make_gain_goal(const GainGoalConfig& config, const Architecture& architecture);

}  // namespace aerotune
