// The settings of the Levenberg-Marquardt solve (Ceres) that every
// identification fit shares.
#pragma once

namespace aerotune {

struct LevenbergMarquardtOptions {
  // At most max_iterations steps (>= 1); converged when the cost changes by
  // less than function_tolerance relative, the largest entry of the
  // projected gradient is below gradient_tolerance, or the step is below
  // parameter_tolerance relative to the unknowns (each >= 0).
  int max_iterations = 200;
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;

  void validate() const;  // InputError naming the first bad field
};

}  // namespace aerotune
