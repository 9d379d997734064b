// A filter block designed in continuous time (A, B, C, D and their
// derivatives per parameter) discretised by zero-order hold or by Tustin
// pre-warped at a frequency that may itself depend on the parameters. One
// formula gives the values and the derivatives. Private to src/blocks.
#pragma once

#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"
#include "aerotune/blocks/block_options.hpp"
#include "blocks/discretization_derivatives.hpp"

namespace aerotune::blocks_detail {

enum class FilterDiscretization { kZeroOrderHold, kTustin };

inline FilterDiscretization filter_discretization(const BlockOptions& options,
                                                  const std::string& fallback) {
  return options.choice("discretization", {"zoh", "tustin"}, fallback) == "zoh"
             ? FilterDiscretization::kZeroOrderHold
             : FilterDiscretization::kTustin;
}

inline const char* to_string(FilterDiscretization d) {
  return d == FilterDiscretization::kZeroOrderHold ? "zoh" : "tustin";
}

struct ContinuousDesign {
  Eigen::MatrixXd a, b, c, d;
  std::vector<RealizationDerivative> derivatives;  // per parameter (empty = zero)
  double prewarp_rad_s = 0.0;                      // Tustin: 0 = none (k = 2/Ts)
  std::vector<double> dprewarp;                    // d prewarp / d parameter (empty = none)
};

// The discrete realisation; `derivatives` receives one per parameter.
inline StateSpace discretize_design(const ContinuousDesign& design, FilterDiscretization method,
                                    double ts, const Channels& states, const Channels& inputs,
                                    const Channels& outputs,
                                    std::vector<RealizationDerivative>& derivatives) {
  DiscreteRealization r;
  if (method == FilterDiscretization::kZeroOrderHold) {
    r = zoh_with_derivatives(design.a, design.b, design.c, design.d, ts, design.derivatives);
  } else {
    double dk_dw = 0.0;
    const double k = tustin_constant(design.prewarp_rad_s, ts, &dk_dw);
    std::vector<double> dk(design.derivatives.size(), 0.0);
    for (std::size_t i = 0; i < design.dprewarp.size(); ++i) dk[i] = dk_dw * design.dprewarp[i];
    r = tustin_with_derivatives(design.a, design.b, design.c, design.d, k, dk, design.derivatives);
  }
  derivatives = std::move(r.derivatives);
  return StateSpace(r.a, r.b, r.c, r.d, ts, states, inputs, outputs);
}

}  // namespace aerotune::blocks_detail
