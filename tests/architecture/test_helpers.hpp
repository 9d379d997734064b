// The architecture tests' request shapes on the reference loop
// (support/reference_problem.hpp).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "aerotune/architecture/architecture.hpp"
#include "support/reference_problem.hpp"

namespace aerotune::testing {

// Frequency-response channels of the reference loop with outputs of every
// kind: plant outputs, plant inputs (X itself), inner controller signals that
// see the plant, and feedforward signals that see only their command
// (R_my = 0: no closure); inputs at the commands and at analysis points.
inline const std::vector<std::string>& mixed_inputs() {
  static const std::vector<std::string> inputs = {"roll.cmd", "pitch.cmd", "yaw.cmd", "heave.cmd",
                                                  "dlat",     "dlon",      "phi",     "hdot"};
  return inputs;
}
inline const std::vector<std::string>& mixed_outputs() {
  static const std::vector<std::string> outputs = {
      "phi", "q", "dlat", "dcol", "roll.u_ff", "pitch.u_ff", "yaw.e_rate", "heave.u_ff"};
  return outputs;
}

// Entry requests on mixed_inputs() x mixed_outputs() of each shape: every
// entry; a few scattered ones (most columns of X unused, one repeated); only
// feedforward outputs (no column of X at all).
inline std::vector<std::vector<std::pair<int, int>>> mixed_entry_requests() {
  std::vector<std::vector<std::pair<int, int>>> requests(3);
  const int no = static_cast<int>(mixed_outputs().size());
  const int ni = static_cast<int>(mixed_inputs().size());
  for (int o = 0; o < no; ++o) {
    for (int i = 0; i < ni; ++i) requests[0].emplace_back(o, i);
  }
  requests[1] = {{0, 0}, {5, 1}, {2, 4}, {3, 3}, {7, 3}, {6, 2}, {0, 0}, {4, 6}};
  requests[2] = {{4, 0}, {5, 1}, {7, 3}, {4, 1}};
  return requests;
}

// The closed loop's exact realisation derivatives against central finite
// differences, every parameter of `arch` (step 1e-6 relative), each matrix
// within `tolerance` of the difference quotient relative to its norm.
inline void expect_closed_loop_derivatives_match_finite_differences(
    Architecture& arch, int model, const std::vector<std::string>& inputs,
    const std::vector<std::string>& outputs, double tolerance) {
  ClosedLoopDerivatives der;
  for (int i = 0; i < arch.num_parameters(); ++i) der.parameters.push_back(i);
  arch.closed_loop(model, inputs, outputs, &der);
  for (std::size_t j = 0; j < der.parameters.size(); ++j) {
    const int p = der.parameters[j];
    const double x0 = arch.parameter(p).value;
    const double h = 1e-6 * std::max(1.0, std::abs(x0));
    arch.set_parameter(p, x0 + h);
    const StateSpace plus = arch.closed_loop(model, inputs, outputs);
    arch.set_parameter(p, x0 - h);
    const StateSpace minus = arch.closed_loop(model, inputs, outputs);
    arch.set_parameter(p, x0);
    const auto check = [&](const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& fd,
                           const char* which) {
      const double scale = std::max(1e-8, fd.norm());
      EXPECT_LT((analytic - fd).norm() / scale, tolerance)
          << which << " wrt " << arch.parameter_ref(p).name;
    };
    check(der.derivatives[j].da, (plus.a() - minus.a()) / (2 * h), "A");
    check(der.derivatives[j].db, (plus.b() - minus.b()) / (2 * h), "B");
    check(der.derivatives[j].dc, (plus.c() - minus.c()) / (2 * h), "C");
    check(der.derivatives[j].dd, (plus.d() - minus.d()) / (2 * h), "D");
  }
}

}  // namespace aerotune::testing
