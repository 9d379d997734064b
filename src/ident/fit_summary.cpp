#include "aerotune/ident/fit_summary.hpp"

namespace aerotune {

const char* to_string(FitTermination termination) {
  switch (termination) {
    case FitTermination::kConverged: return "converged";
    case FitTermination::kMaxIterations: return "max iterations";
    case FitTermination::kNothingToFit: return "nothing to fit";
  }
  return "?";
}

}  // namespace aerotune
