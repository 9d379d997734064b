// Output variance for white-noise inputs (H2), as systune's Variance: per
// model, T the discrete closed loop (A, B, C, D) from `inputs` to `outputs`,
// each input an independent white sequence of variance input_variance per
// sample,
//   variance = input_variance trace(C P C^T + D D^T),   P = A P A^T + B B^T,
//   value = variance / max_variance,
// the sum of the outputs' steady-state variances (||T||_2^2 input_variance).
// One piece per model. Gradient, with Q = A^T Q A + C^T C:
//   d variance = 2 input_variance (<dA, Q A P> + <dB, Q B> + <dC, C P> + <dD, D>).
// The Gramians are summed by doubling (P_{2k} = P_k + A^k P_k A^kT), which
// converges for a stable loop; an unstable loop has no variance
// (NumericalError, as the time-domain goals).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_common.hpp"

namespace aerotune {

struct VarianceGoalConfig {
  GoalCommon common;
  std::vector<std::string> inputs, outputs;  // signal names, each non-empty
  double input_variance = 1.0;               // per-sample variance of each input, > 0
  double max_variance = 1.0;                 // bound on the summed output variance, > 0
};

std::unique_ptr<Goal> make_variance_goal(const VarianceGoalConfig& config,
                                         const Architecture& architecture);

}  // namespace aerotune
