// The second phase of a tune: the soft goal is a minimax over loops and
// models, so once one piece is the largest the others no longer shape the
// design (their loops' gains drift, or sit at bounds without cause). From
// a tuned design with largest soft value t*, this lowers the sum of every
// soft piece subject to
//   every soft piece <= t* (1 + soft_tolerance)   (the worst is held),
//   every hard piece <= 1 - feasibility_tolerance (still met),
// within the parameter bounds, by NLopt SLSQP in the tuner's scaling. The
// result is taken only when it meets both and its sum is lower.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/tune/tune_options.hpp"

namespace aerotune {

struct SoftRefinementOptions {
  // The worst soft value may rise by this fraction of itself (after
  // systune's SoftTol), >= 0.
  double soft_tolerance = 1e-3;
  // Goal-set evaluations at most (values and gradients), >= 2.
  int max_evaluations = 200;
  // NLopt's stopping tolerances (relative change of the sum; of y).
  double function_tolerance = 1e-6;
  double parameter_tolerance = 1e-8;
};

struct SoftRefinementResult {
  Eigen::VectorXd tunable_values;  // the refined design (the given one when not improved)
  bool improved = false;
  double worst_before = 0.0, worst_after = 0.0;  // largest soft piece
  double sum_before = 0.0, sum_after = 0.0;      // sum of the soft pieces
  double hard_after = 0.0;                       // largest hard piece
  int evaluations = 0;
};

// `tunable_values` in Architecture::tunable_parameters() order (physical);
// `tune` gives the scaling, the feasibility tolerance and the evaluation
// error policy (a throwing evaluation ends the phase with the given design).
SoftRefinementResult refine_soft_goals(const Architecture& architecture,
                                       const std::vector<const Goal*>& goals,
                                       const Eigen::VectorXd& tunable_values,
                                       const TuneOptions& tune,
                                       const SoftRefinementOptions& options = {},
                                       const GoalContextOptions& context = {});

}  // namespace aerotune
