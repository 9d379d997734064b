// Options of a tune (Ceres-style: every field has a default and says what
// it means, with its formula and units). validate() checks them all in one
// place; tune() calls it and throws InputError naming the violated rule.
//
// The problem solved (epigraph form, over every model at once):
//   minimise t over (y, t)
//   subject to  soft_i(x(y)) <= t   for every active soft piece i,
//               hard_j(x(y)) <= 1   for every active hard piece j,
//               y_lower <= y <= y_upper  (Ipopt also t >= ipopt_epigraph_lower_bound),
// where y are the tunable parameters in optimiser scaling (see `scaling`)
// and x(y) the physical values. Without soft goals it is a feasibility
// problem: minimise t subject to hard_j <= t (the largest hard value).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace aerotune {

enum class TuneBackend {
  kNlopt,  // NLopt, local gradient-based algorithm `nlopt_algorithm`
  kIpopt,  // Ipopt interior point, exact first derivatives, L-BFGS Hessian
};

enum class NloptAlgorithm {
  kSlsqp,  // sequential least-squares quadratic programming (Kraft)
  kCcsaq,  // conservative convex separable quadratic approximations (Svanberg)
};

// How a tunable parameter maps to the optimiser variable y.
enum class ParameterScaling {
  // kLog for a positive gain (0 < lower, upper finite), kLinear otherwise.
  kAuto,
  // Always linear: y = (x - lower) / (upper - lower) for finite bounds.
  kLinear,
};

// What an exception thrown by a goal evaluation does to the tune.
enum class EvaluationErrorPolicy {
  // The failing start stops; the other starts are stopped too and tune()
  // rethrows the exception of the lowest-numbered failing start.
  kFail,
  // The failing start ends with error kEvaluationFailed and its message; the
  // other starts go on. tune() rethrows only when every start failed.
  kSkipStart,
};

const char* to_string(TuneBackend backend);
const char* to_string(NloptAlgorithm algorithm);
const char* to_string(ParameterScaling scaling);
const char* to_string(EvaluationErrorPolicy policy);
// Parse the names to_string() gives ("nlopt", "ipopt"; "slsqp", "ccsaq";
// "auto", "linear"; "fail", "skip-start"). False for an unknown name.
bool parse_tune_backend(const std::string& name, TuneBackend* backend);
bool parse_nlopt_algorithm(const std::string& name, NloptAlgorithm* algorithm);
bool parse_parameter_scaling(const std::string& name, ParameterScaling* scaling);
bool parse_evaluation_error_policy(const std::string& name, EvaluationErrorPolicy* policy);
// The valid names, for did-you-mean messages.
std::vector<std::string> tune_backend_names();
std::vector<std::string> nlopt_algorithm_names();

// Passed to the progress callback each time a start finishes.
struct TuneProgress {
  int start = 0;              // index of the start that just finished
  int starts_finished = 0;    // how many of starts_total have finished (k of N)
  int starts_total = 0;       // N
  bool best_feasible = false; // the best start so far meets every hard goal
  double best_soft = 0.0;     // its largest soft value (NaN without soft goals)
  double best_hard = 0.0;     // its largest hard value (NaN without hard goals)
  int evaluations = 0;        // goal-set evaluations so far, all starts
  double elapsed_s = 0.0;     // wall time since the solve phase began (s)
};

struct TuneOptions {
  // Which solver runs each start.
  TuneBackend backend = TuneBackend::kNlopt;
  // NLopt algorithm (backend kNlopt only).
  NloptAlgorithm nlopt_algorithm = NloptAlgorithm::kSlsqp;

  // Number of starts N >= 1. Start 0 is the architecture's current
  // (spec start) parameter values; starts 1..N-1 are drawn uniformly in the
  // scaled bounds box (see unbounded_sample_half_width).
  int starts = 1;
  // Seed of the random starts. Start k's sample depends only on (seed, k):
  // splitmix64(splitmix64(seed) ^ k) seeds a std::mt19937_64, whose raw
  // 64-bit outputs u give uniforms (u >> 11) * 2^-53 in [0, 1).
  std::uint64_t seed = 0;
  // Worker threads; 0 = every hardware thread. min(threads, starts) run.
  // The result does not depend on it (bitwise).
  int threads = 0;

  // Limits per start. Iterations: Ipopt's iterations; NLopt has no iteration
  // count of its own, so there iterations = gradient evaluations - 1 (SLSQP
  // evaluates the gradient once per major iteration, and at the start).
  int max_iterations = 500;
  // Goal-set evaluations (every goal on every model at one point, with or
  // without gradient) per start.
  int max_evaluations = 5000;
  // Wall time per start (s); 0 = no limit. A limit that fires makes the
  // result depend on machine speed (no longer bitwise reproducible).
  double max_time_in_seconds = 0.0;

  // NLopt: stop when a step changes t by less than function_tolerance * |t|
  // (ftol_rel) ...
  double function_tolerance = 1e-8;
  // ... or moves every scaled variable by less than parameter_tolerance
  // (xtol_abs, y units; y spans [0, 1] for a bounded parameter) or
  // parameter_tolerance * |y_i| (xtol_rel).
  double parameter_tolerance = 1e-8;
  // Ipopt: `tol`, the scaled optimality (KKT) error at which it stops.
  double optimality_tolerance = 1e-7;
  // Stop a start once its soft goals stall (after MATLAB systune's
  // SoftTol): when the last soft_tolerance_window + 1 iterations (gradient
  // evaluations) were all at points meeting every hard goal and the best
  // soft value came down by less than soft_tolerance * soft over them:
  //   soft_best(k - window) - soft_best(k) <= soft_tolerance * soft_best(k).
  // Iterations at infeasible points restart the count: a solver on its way
  // back from an excursion is still making progress. But once a feasible
  // point is known, the start also stops when the best soft value has not
  // come down by soft_tolerance * soft over the last 5 * soft_tolerance_window
  // iterations, feasible or not: a solver that left its best point for an
  // infeasible region and does not come back (Ipopt can spend most of a
  // start so). Termination kSoftTolerance. Local solvers otherwise spend
  // most of their evaluations polishing the last 0.1 %. 0 disables the
  // test (dimensionless, >= 0; window >= 1 iterations).
  double soft_tolerance = 1e-3;
  int soft_tolerance_window = 10;
  // A start that fails a stabilising goal (Goal::stabilising(): the
  // stability goal) first minimises the stabilising goals alone until they
  // are met, then solves the whole problem from there (systune does the
  // same). Random starts in a wide box are mostly unstable, where the step
  // responses of the tracking goals overflow and stop the solver. Both
  // phases count towards the start's evaluations and iterations; the
  // evaluation and iteration limits apply to each phase, the time limit to
  // the whole start.
  bool stabilise_first = true;
  // A point meets the hard goals when every hard value <= 1 +
  // feasibility_tolerance. Also NLopt's constraint tolerance and Ipopt's
  // constr_viol_tol; the solvers are given hard_j <= 1 - feasibility_tolerance,
  // so a converged design meets every bound of 1 itself, not only within
  // the tolerance.
  double feasibility_tolerance = 1e-6;

  // Parameter scaling (see ParameterScaling), every bounded y in [0, 1]:
  //   positive gain, 0 < lower < upper < inf (kAuto):
  //     y = (ln x - ln lower) / (ln upper - ln lower);
  //   gain in [0, U] (kAuto): log with a floor f = log_floor_fraction * U,
  //     y = ln((x + f) / f) / ln((U + f) / f)   (0 reachable, small gains resolved);
  //   otherwise (or kLinear): y = (x - lower) / (upper - lower).
  // A bound with |bound| >= kInfiniteBound is infinite; a parameter with an
  // infinite bound is scaled y = (x - x0) / max(|x0|, 1) (x0 its start
  // value), or y = ln(x / x0) when 0 < lower and upper is infinite (kAuto).
  ParameterScaling scaling = ParameterScaling::kAuto;
  double log_floor_fraction = 1e-3;  // f / U, in (0, 1)
  // Random start k (k >= 1) samples each y_i uniformly in
  //   [y0_i - start_spread (y0_i - y_lower_i), y0_i + start_spread (y_upper_i - y0_i)],
  // y0 the scaled start value: start_spread = 1 is the whole bounds box,
  // smaller values stay nearer the spec's start. An infinite side is
  // replaced by y0 -+ unbounded_sample_half_width (y units, so x0 +-
  // unbounded_sample_half_width * max(|x0|, 1) on a linear parameter).
  double start_spread = 1.0;  // in (0, 1]
  double unbounded_sample_half_width = 1.0;
  static constexpr double kInfiniteBound = 1e20;

  // A tuned parameter is reported at a bound (TuneSummary::active_bounds)
  // when its scaled value y is within active_bound_tolerance of the
  // bound's (y units: a bounded parameter's y spans [0, 1]), in [0, 0.5).
  double active_bound_tolerance = 1e-6;

  // Ipopt only: lower bound on the epigraph variable t (soft values below
  // it are not pursued further). Without it Ipopt's filter line search
  // trades feasibility for a t far below every soft value and stalls (seen
  // where the optimum is a zero tracking gap, the apex of a norm).
  // Normalised values of the margin, sensitivity, gain, authority and
  // tracking kinds are >= 0, so 0 loses nothing for them. -inf: no bound.
  // (NLopt's SLSQP converges worse with a bound on t; it gets none.)
  double ipopt_epigraph_lower_bound = 0.0;

  EvaluationErrorPolicy evaluation_errors = EvaluationErrorPolicy::kFail;

  // Called (serialised, from a worker thread) each time a start finishes.
  // Return false to stop: running starts end with termination kStopped and
  // pending ones do not run. The library prints nothing itself.
  std::function<bool(const TuneProgress&)> progress;
};

// True when every option is valid; otherwise false and `message` names the
// violated rule, e.g. "tune options: starts = 0 violates starts >= 1".
bool validate(const TuneOptions& options, std::string* message);

}  // namespace aerotune
