// How an identification fit ended (frequency_fit.hpp, output_error_fit.hpp).
#pragma once

#include <string>

namespace aerotune {

enum class FitTermination {
  kConverged,      // a tolerance on the cost, its gradient or the step was met
  kMaxIterations,  // the iteration cap was reached first; the values are the best found
  kNothingToFit,   // no free parameter: the cost at the given values
};
const char* to_string(FitTermination termination);  // "converged", "max iterations", "nothing to fit"

struct FitSummary {
  FitTermination termination = FitTermination::kConverged;
  std::string message;  // one line: how it ended, with the figures
  int iterations = 0;   // Levenberg-Marquardt iterations (accepted and rejected steps)
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double seconds = 0.0;  // wall time of the solve
};

}  // namespace aerotune
