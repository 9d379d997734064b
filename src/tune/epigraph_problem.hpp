// The epigraph form of a tune, as both backends see it (tune_options.hpp):
// variables z = (y_0 .. y_{n-1}, t), objective t, and one inequality
// c_r(z) <= 0 per goal piece (fixed count, in goal/model/piece order):
//   soft piece:                   c = v - t
//   hard piece, soft goals exist: c = v - 1
//   hard piece, no soft goals:    c = v - t   (minimise the largest hard value)
//   inactive (padding) piece:     c = -1, zero gradient
// with v the piece's value at x(y) and dv/dy = dv/dx * dx/dy.
//
// It also keeps the run's bookkeeping, so both backends behave the same:
// evaluation counts, limits, stop requests, a caught exception, and the best
// point seen (feasible first, then smallest soft; see better()).
#pragma once

#include <Eigen/Dense>
#include <atomic>
#include <chrono>
#include <exception>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/tune/tune.hpp"
#include "tune/parameter_scaling.hpp"

namespace aerotune::tune_detail {

struct GoalRows {
  const Goal* goal = nullptr;
  int num_models = 0;  // goal->models().size()
  int pieces = 0;      // goal->pieces_per_model()
  int first_row = 0;   // its first constraint row
};

// Which goal pieces become which constraint rows. Built once per tune.
struct ProblemLayout {
  std::vector<GoalRows> goals;
  int num_tunables = 0;
  int num_rows = 0;
  bool has_soft = false;
  bool has_hard = false;
  double feasibility_tolerance = 1e-6;
  double t_lower = 0.0;  // lower bound of t

  // Throws InputError for no goals, a goal with no models or no pieces.
  ProblemLayout(const std::vector<const Goal*>& goals, int num_tunables,
                double feasibility_tolerance, double t_lower);
};

// The values that rank a point.
struct PointScore {
  double soft = 0.0;  // largest soft goal value (NaN without soft goals)
  double hard = 0.0;  // largest hard goal value (NaN without hard goals)
  bool feasible = false;
};

// a strictly better than b: feasible beats infeasible; two feasible points by
// soft (by hard without soft goals); two infeasible ones by hard.
bool better(const PointScore& a, const PointScore& b, bool has_soft);

// Whether a start's result is where its solver ended (`final`) rather than
// the best point it evaluated (`best`, if any): the final point unless the
// best is better, and even then when the final point meets the hard goals
// with a soft value within soft_tolerance (relative) of the best's (the
// best may be ahead only by sitting within the feasibility tolerance of a
// bound that the solver keeps strictly). A solver stopped by the stall
// test or a limit can end on a trial point well behind its best.
bool prefer_final_point(const PointScore& final, const PointScore* best, bool has_soft,
                        double soft_tolerance);

// Why a run must stop.
enum class StopReason {
  kNone,
  kEvaluationError,  // a goal evaluation threw (exception())
  kMaxEvaluations,
  kMaxIterations,    // gradient-evaluation limit (NLopt's iterations)
  kMaxTime,
  kStopped,          // external stop request
  kNonFinite,        // a goal gave a non-finite value or gradient (NLopt stops on it)
  kSoftTolerance,    // feasible and the soft value stalled (TuneOptions::soft_tolerance)
  kFeasible,         // a feasible point was found (RunLimits::stop_when_feasible)
};

struct RunLimits {
  int max_evaluations = 1 << 30;
  int max_gradient_evaluations = 1 << 30;
  double max_time_s = 0.0;  // 0: none
  double soft_tolerance = 0.0;  // 0: no stall test (TuneOptions::soft_tolerance)
  int soft_tolerance_window = 10;
  bool stop_when_feasible = false;  // stop at the first point meeting every hard goal
  std::chrono::steady_clock::time_point start_time = std::chrono::steady_clock::now();
  const std::atomic<bool>* stop = nullptr;  // external stop request, may be null
};

class EpigraphProblem {
 public:
  EpigraphProblem(const ProblemLayout& layout, const VariableScaling& scaling,
                  GoalEvaluator& evaluator, RunLimits limits);

  int num_variables() const { return layout_.num_tunables + 1; }
  int num_constraints() const { return layout_.num_rows; }
  // Bounds of z: the scaled parameter bounds (+-inf when infinite), t >= t_lower.
  void variable_bounds(double* lower, double* upper) const;

  enum class Status { kOk, kNonFinite, kStop };
  // Makes sure values (and, if `gradient`, gradients) at z are available,
  // evaluating the goals only when z's y-part differs from the last point or
  // a gradient is missing. kStop: the run must end now (stop_reason() says
  // why); kNonFinite: a value or gradient at z is not finite (c and jacobian
  // are then undefined; the point is never the best).
  Status evaluate(const double* z, bool gradient);
  // The solver's final point z: evaluated (values only) unless it is the
  // last point, ignoring limits and stop requests (one more evaluation), so
  // a start can report where its solver ended. False when that is not
  // possible (an exception was caught, the values are not finite).
  bool final_point(const double* z, PointScore* score, Eigen::VectorXd* x);
  // Constraint values c (num_constraints()) at the last evaluated point
  // with t = z[n].
  void constraints(const double* z, double* c) const;
  // Row-major num_constraints() x num_variables() Jacobian at the last
  // point evaluated with gradient.
  void jacobian(double* jac) const;

  // Largest active soft piece value (largest hard one without soft goals)
  // at the last evaluated point, at least t_lower: the natural start for t.
  double epigraph_start() const;

  // After kNonFinite: which goal on which model, e.g. "goal 'step-tracking'
  // has a non-finite value on model 2".
  const std::string& non_finite_message() const { return non_finite_; }
  StopReason stop_reason() const { return stop_reason_; }
  const std::string& stop_message() const { return stop_message_; }
  std::exception_ptr exception() const { return exception_; }
  // Makes later evaluate() calls return kStop with this reason.
  void request_stop(StopReason reason, const std::string& message);

  int evaluations() const { return evaluations_; }
  int gradient_evaluations() const { return gradient_evaluations_; }

  bool has_best() const { return has_best_; }
  const PointScore& best_score() const { return best_score_; }
  const Eigen::VectorXd& best_values() const { return best_x_; }  // physical

 private:
  bool check_interrupts();  // stop request, time limit
  bool check_limits(bool gradient);  // those, and the evaluation limits
  Status evaluate_now(const double* z, bool gradient);
  PointScore score() const;
  void check_stall(bool feasible);  // after a gradient evaluation: the soft-tolerance test

  const ProblemLayout& layout_;
  const VariableScaling& scaling_;
  GoalEvaluator& evaluator_;
  RunLimits limits_;

  std::vector<std::vector<GoalValue>> values_;  // per goal, per model slot
  Eigen::VectorXd last_y_, x_, dxdy_;
  bool has_values_ = false, has_gradient_ = false, last_finite_ = false;
  Eigen::VectorXd piece_value_;  // per row; inactive rows hold -1 + rhs (so c = -1)
  Eigen::VectorXi row_uses_t_;   // 1 when c = v - t
  Eigen::VectorXi row_active_;
  Eigen::MatrixXd piece_gradient_;  // rows x n, d v / d y

  int evaluations_ = 0, gradient_evaluations_ = 0;
  StopReason stop_reason_ = StopReason::kNone;
  std::string stop_message_;
  std::string non_finite_;
  std::exception_ptr exception_;

  bool has_best_ = false;
  PointScore best_score_;
  Eigen::VectorXd best_x_;
  // Best soft value after each of the latest consecutive gradient
  // evaluations at feasible points.
  std::vector<double> best_soft_history_;
  // The longer stall window (kExcursionWindows soft_tolerance_windows,
  // every iteration counting): the best soft value when it last improved by
  // soft_tolerance, and the iterations since (-1: no feasible point yet).
  static constexpr int kExcursionWindows = 5;
  double progress_anchor_ = 0.0;
  int iterations_since_progress_ = -1;
};

}  // namespace aerotune::tune_detail
