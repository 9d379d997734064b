// What a tune did: per start and overall. "The call failed" (StartError,
// with a message) is kept apart from "how the solve ended" (Termination).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "aerotune/tune/tune_options.hpp"

namespace aerotune {

// How a start's solve ended.
enum class TuneTermination {
  kConverged,         // the solver's convergence test passed
  kSoftTolerance,     // feasible, and the soft value stalled (options.soft_tolerance)
  kRoundoffLimited,   // no further progress possible at working precision (usually usable)
  kMaxIterations,     // options.max_iterations reached
  kMaxEvaluations,    // options.max_evaluations reached
  kMaxTime,           // options.max_time_in_seconds reached
  kInfeasible,        // ended without meeting every hard goal
  kStopped,           // stopped from outside (progress callback, another start's error)
  kNumericalFailure,  // the solver failed numerically (line search, restoration, non-finite value)
  kNotRun,            // never started (stopped before its turn)
};

// Whether the start's solve could be carried out at all.
enum class StartError {
  kNone,
  kEvaluationFailed,  // a goal evaluation threw; message is its what()
  kSolverFailed,      // the solver rejected the problem or failed internally
};

const char* to_string(TuneTermination termination);
const char* to_string(StartError error);

struct StartSummary {
  int index = 0;
  TuneTermination termination = TuneTermination::kNotRun;
  StartError error = StartError::kNone;
  std::string message;       // solver's or error's words; "" when nothing to add
  int iterations = 0;        // see TuneOptions::max_iterations for NLopt's meaning
  int evaluations = 0;       // goal-set evaluations, with or without gradient
  int gradient_evaluations = 0;
  double time_s = 0.0;       // wall time of this start
  bool feasible = false;     // its best point meets every hard goal
  double soft = std::numeric_limits<double>::quiet_NaN();  // largest soft value at its best point
  double hard = std::numeric_limits<double>::quiet_NaN();  // largest hard value at its best point
  std::vector<double> start_values;  // tunable values it started from (physical)
  std::vector<double> best_values;   // tunable values of its best point (physical)
};

// One goal on one model at the final point.
struct GoalReport {
  int goal = 0;           // index into the goals passed to tune()
  std::string name;       // goal name
  std::string kind;       // goal kind
  bool hard = false;
  int model = 0;          // architecture model index
  std::string model_name;
  double value = std::numeric_limits<double>::quiet_NaN();  // normalised, <= 1 met
  bool met = false;       // value <= 1 + feasibility_tolerance
  std::string where;      // where the value is attained, from the goal
  double frequency_hz = std::numeric_limits<double>::quiet_NaN();
};

// A tuned parameter that ends at one of its bounds: the bound, not the
// goals, then decides its value (TuneOptions::active_bound_tolerance).
struct ActiveBound {
  int parameter = 0;      // architecture parameter index
  std::string name;       // e.g. "pitch.kP"
  double value = 0.0;     // its tuned value
  double bound = 0.0;     // the bound it sits at
  bool upper = false;     // the upper bound (else the lower)
};

struct TuneSummary {
  TuneBackend backend = TuneBackend::kNlopt;
  NloptAlgorithm nlopt_algorithm = NloptAlgorithm::kSlsqp;
  int num_parameters = 0;   // tunable parameters
  int num_constraints = 0;  // smooth pieces seen by the solver (soft + hard)
  int threads = 0;          // worker threads used
  std::uint64_t seed = 0;

  // Overall: the best start's termination, or kInfeasible when no start met
  // every hard goal (then `message` says which goal on which model is
  // furthest from met, and by how much).
  TuneTermination termination = TuneTermination::kNotRun;
  std::string message;
  int best_start = -1;
  bool feasible = false;
  double soft = std::numeric_limits<double>::quiet_NaN();  // largest soft value (NaN: no soft goals)
  double hard = std::numeric_limits<double>::quiet_NaN();  // largest hard value (NaN: no hard goals)

  int iterations = 0;             // all starts
  int evaluations = 0;            // all starts, plus the final analysis
  int gradient_evaluations = 0;

  double setup_time_s = 0.0;      // validation, problem layout, per-thread copies
  double solve_time_s = 0.0;      // every start (wall time)
  double analysis_time_s = 0.0;   // final evaluation of every goal at the best point
  double total_time_s = 0.0;

  std::vector<StartSummary> starts;  // one per start, by index
  std::vector<GoalReport> goals;     // every goal on every model it applies to, at the best point
  // The hard goal furthest from met at the best point (index into `goals`;
  // -1 without hard goals).
  int worst_hard = -1;
  // Every tunable parameter at one of its bounds at the best point, in
  // tunable_parameters() order.
  std::vector<ActiveBound> active_bounds;

  // One line: "soft 0.396, hard 0.998 (feasible), start 3 of 8, converged,
  // 412 evaluations, 0.61 s".
  std::string brief_report() const;
  // Several lines: the brief line, timing per phase, every start, every
  // goal on every model.
  std::string full_report() const;
};

}  // namespace aerotune
