// The outward command-filter sweep (docs/reference/tuning-problem.md, "The
// outward sweep"): each axis's command-filter natural frequency wn is
// raised step by step, re-tuning every goal at each step from the previous
// step's gains (the soft goal's reference model is the command filter, so
// it moves with wn), until a hard goal can no longer be met or the
// actuators are fully used for a large step (about 30 deg) in the nonlinear
// hybrid simulation. The bracket between the last good and the first bad wn
// is then bisected to a tolerance. When the spec's own wn is already past
// the limit, the sweep steps inward instead until a wn is good. The result is the gains at the highest
// good wn, ready for export.
//
// One at a time (the default): the axes are swept in turn, each with the
// others held at their final wn (an axis's limit does not cap the others,
// and the coupled plant is always tuned with every loop closed). Together:
// every swept axis moves by the same step at once and all stop at the
// first failure.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune_options.hpp"

namespace aerotune {

struct SweepOptions {
  // Loops (by name) to sweep, in this order; empty = every loop with a
  // command filter, diagram order.
  std::vector<std::string> axes;
  // First wn (Hz); NaN = each axis's current wn.
  double from_hz = std::numeric_limits<double>::quiet_NaN();
  // wn increment per step (Hz), > 0.
  double step_hz = 0.1;
  // Highest wn tried (Hz); NaN = 0.4 x Nyquist (a command filter near
  // Nyquist is no longer a smooth reference).
  double to_hz = std::numeric_limits<double>::quiet_NaN();
  // Bisection stops when last bad - last good <= tolerance_hz (Hz), > 0.
  double tolerance_hz = 0.02;
  // Together instead of one axis at a time (see above).
  bool together = false;

  // The large step of the actuator check: step_deg (deg, converted to rad)
  // on an axis with an angle; rate_step (command units, e.g. ft/s for a
  // climb rate) on a rate-only axis. > 0.
  double step_deg = 30.0;
  double rate_step = 5.0;
  // The actuators count as fully used when the largest actuator command
  // before saturation reaches actuator_limit x its range half-width on any
  // model (1: the actuator just saturates), > 0.
  double actuator_limit = 1.0;
  // Simulated time of the large step (s), > 0.
  double simulation_s = 5.0;

  // Options of each re-tune. The sweep sets the start values (the previous
  // good step's gains); `starts` beyond 1 adds seeded random starts.
  TuneOptions tune;
  // After each feasible re-tune, the second phase (tune/soft_refinement.hpp):
  // the worst soft value held within tune.soft_tolerance, every hard goal
  // met, the sum of the soft pieces lowered, so every axis tracks as well
  // as it can and no gain sits at a bound without cause.
  bool second_phase = true;
  int second_phase_evaluations = 100;  // goal-set evaluations at most, >= 2

  // Throws InputError naming the violated rule.
  void validate() const;
};

// One wn tried.
struct SweepStep {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  std::vector<std::string> axes;  // the axes moved to wn (one unless together)
  std::string phase;              // "step", "inward" (the start was already past the limit) or "bisect"
  double wn_hz = kNaN;
  double t90_reference_s = kNaN;        // t90 of the command filter's own step (first axis)
  std::vector<double> t90_by_model_s;   // achieved t90 (linear closed loop, unit step), per model
  double soft = kNaN, hard = kNaN;      // after the re-tune (and the second phase)
  // The second phase: the sum of the soft pieces before and after (NaN
  // when it did not run), and whether its design was taken.
  double soft_sum_before = kNaN, soft_sum_after = kNaN;
  bool refined = false;
  bool feasible = false;
  std::string worst_goal, worst_model;  // the hard goal closest to (or furthest past) its bound
  double worst_value = kNaN;
  double peak_actuator = kNaN;          // largest actuator command fraction, large step, any model
  std::string peak_actuator_name;       // which actuator, on which model ("dlat on nominal")
  bool ok = false;                      // feasible and peak_actuator < actuator_limit
  std::string stopped_by;               // "" when ok; "actuator" or "goal <name> on <model>"
  int evaluations = 0;
  double time_s = 0.0;
};

struct SweepAxisResult {
  std::string axis;
  double start_hz = std::numeric_limits<double>::quiet_NaN();
  // Highest good wn (Hz); NaN when even the first step failed (the axis
  // keeps its start wn and the spec's gains).
  double wn_hz = std::numeric_limits<double>::quiet_NaN();
  // What stopped it: "actuator", "goal <name> on <model>", "range" (to_hz
  // reached while still good), or "first step: ..." when nothing was good.
  std::string stopped_by;
  double t90_s = std::numeric_limits<double>::quiet_NaN();  // achieved, slowest model, at wn_hz
  // The command filter's own t90 at wn_hz: the response asked for.
  double t90_reference_s = std::numeric_limits<double>::quiet_NaN();
  double peak_actuator = std::numeric_limits<double>::quiet_NaN();  // at wn_hz
};

struct SweepResult {
  std::vector<SweepAxisResult> axes;
  std::vector<SweepStep> steps;  // every wn tried, in order
  // The gains at the highest good wn of every axis (every parameter, the
  // command filters' wn included), with the re-tune's result and goals.
  GainsFile gains;
  bool feasible = false;  // the final gains meet every hard goal
  double time_s = 0.0;
};

// Called after every step (serialised); return false to stop the sweep
// (the result then holds what was found so far).
using SweepProgress = std::function<bool(const SweepStep&)>;

// Throws InputError for bad options or an axis the spec does not have (with
// did-you-mean) or that has no command filter.
SweepResult run_sweep(const TuningSpec& spec, const SweepOptions& options,
                      const SweepProgress& progress = {});

// The stopping rule on its own: from `start`, try start + k step (k = 0,
// 1, ...) while <= to; at the first bad value bisect [last good, first bad]
// until its width <= tolerance. When `start` itself is bad, try start - k
// step (phase "inward") down to `lowest` until one is good, then bisect the
// same way. `try_wn(wn, phase)` returns whether wn is good; phase is
// "step", "inward" or "bisect". Returns the highest good wn (NaN when none
// is found) and sets `*first_bad` to the lowest bad wn above it (NaN when
// none up to `to`).
double search_limit(double start, double step, double to, double lowest, double tolerance,
                    const std::function<bool(double wn, const std::string& phase)>& try_wn,
                    double* first_bad);

}  // namespace aerotune
