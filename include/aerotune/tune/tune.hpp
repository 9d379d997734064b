// The optimiser: finds the tunable parameters that meet every hard goal on
// every model and make the largest soft value as small as possible, from
// several seeded random starts run on a thread pool. See tune_options.hpp
// for the problem and its options.
//
//   TuneResult r = tune(architecture, goals, options);
//   architecture.set_parameter_values(r.parameters);
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/tune/tune_options.hpp"
#include "aerotune/tune/tune_summary.hpp"

namespace aerotune {

struct TuneResult {
  Eigen::VectorXd parameters;       // every architecture parameter (physical), best start
  Eigen::VectorXd tunable_values;   // the tunable ones, Architecture::tunable_parameters() order
  TuneSummary summary;
};

// One worker's means to evaluate the goals: owns its own state (an
// Architecture copy, a goal context), so workers never share mutable data.
class GoalEvaluator {
 public:
  virtual ~GoalEvaluator() = default;
  // Sets the tunable parameters (physical, tunable_parameters() order) and
  // evaluates goal g into out[g] (one GoalValue per goals[g]->models()
  // entry); piece gradients only when `gradient`.
  virtual void evaluate(const Eigen::VectorXd& tunable_values, bool gradient,
                        std::vector<std::vector<GoalValue>>& out) = 0;
  // Only the goals listed (indices into the goals): out[i] for goals[i].
  // The default evaluates every goal and keeps those; the default
  // evaluator evaluates only these.
  virtual void evaluate_subset(const Eigen::VectorXd& tunable_values, bool gradient,
                               const std::vector<int>& goals,
                               std::vector<std::vector<GoalValue>>& out);
};

// Makes a fresh evaluator for each start and for the final analysis. Calls
// are serialised (one at a time) but may come from worker threads.
using GoalEvaluatorFactory = std::function<std::unique_ptr<GoalEvaluator>()>;

// The default evaluator: a deep copy of `architecture` and a GoalContext of
// its own on that copy, evaluating `goals` (shared: const-evaluable with a
// per-thread context) in order.
std::unique_ptr<GoalEvaluator> make_goal_evaluator(const Architecture& architecture,
                                                   const std::vector<const Goal*>& goals,
                                                   const GoalContextOptions& context = {});

// Every goal on every model it applies to, evaluated once at
// `tunable_values` (physical, tunable_parameters() order) by `evaluator`:
// the reports tune() puts in TuneSummary::goals, so that a later analysis
// of a gains file (same evaluator kind, same values) reproduces them bit
// for bit.
struct GoalEvaluation {
  std::vector<GoalReport> goals;
  double soft = -std::numeric_limits<double>::infinity();  // largest soft value (-inf: none)
  double hard = -std::numeric_limits<double>::infinity();  // largest hard value (-inf: none)
  bool feasible = true;  // every hard value <= 1 + feasibility_tolerance
  int worst_hard = -1;   // index into goals of the largest hard value; -1 without hard goals
};
GoalEvaluation evaluate_goal_reports(const Architecture& architecture,
                                     const std::vector<const Goal*>& goals,
                                     GoalEvaluator& evaluator,
                                     const Eigen::VectorXd& tunable_values,
                                     double feasibility_tolerance);

// Tunes `architecture`'s tunable parameters (start values, bounds) for
// `goals`. Throws InputError for invalid options or an ill-posed problem
// (no goals, no tunable parameters, a goal naming a model that does not
// exist); rethrows a goal evaluation's exception as EvaluationErrorPolicy
// says. The architecture is not modified. `context` configures every
// worker's GoalContext (frequency grid, peak refinement).
TuneResult tune(const Architecture& architecture, const std::vector<const Goal*>& goals,
                const TuneOptions& options, const GoalContextOptions& context = {});
TuneResult tune(const Architecture& architecture, const std::vector<std::unique_ptr<Goal>>& goals,
                const TuneOptions& options, const GoalContextOptions& context = {});
// Same, with evaluators from `evaluators` (e.g. for goals that need a
// special context). The goals still give names, kinds, models, hard flags
// and piece counts.
TuneResult tune(const Architecture& architecture, const std::vector<const Goal*>& goals,
                const GoalEvaluatorFactory& evaluators, const TuneOptions& options);

}  // namespace aerotune
