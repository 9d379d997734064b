// The one door to Ceres: bounded Levenberg-Marquardt over a residual
// callback with an analytic Jacobian, shared by the identification fits.
#pragma once

#include <Eigen/Dense>
#include <functional>

#include "aerotune/ident/fit_summary.hpp"
#include "aerotune/ident/levenberg_marquardt_options.hpp"

namespace aerotune {

struct LeastSquaresProblem {
  int num_residuals = 0;
  // r(x) and, when jacobian is not null, dr/dx (num_residuals x x.size()).
  // Returns false where r cannot be evaluated (the step is then rejected).
  std::function<bool(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* jacobian)> evaluate;
  Eigen::VectorXd lower, upper;  // per unknown, +-inf for none
};

// Minimises sum r(x)^2 from x (inside the bounds) and leaves the solution
// in x. Costs in the summary are sum r^2. Throws NumericalError when r
// cannot be evaluated at the start or the solver fails.
FitSummary solve_least_squares(const LeastSquaresProblem& problem, Eigen::VectorXd& x,
                               const LevenbergMarquardtOptions& settings);

}  // namespace aerotune
