// Lightly damped structural modes added to a rigid-body model, as flight
// models grow them: mode i has natural frequency f_i (spread evenly on a
// log scale over [from_hz, to_hz]), damping zeta, is driven by the named
// inputs and seen by the named outputs through its rate eta_i':
//   eta_i'' + 2 zeta w_i eta_i' + w_i^2 eta_i = sum_j g_ij u_j,
//   y_k += sum_i c_ik eta_i',
// with gains of alternating sign scaled by `coupling` (so that the modes
// do not all push one way). A mode's peak contribution to y_k / u_j is
// g c / (2 zeta w). States: the model's, then (eta_i, eta_i') per mode.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune::testing {

struct StructuralModes {
  int count = 20;
  double from_hz = 12.0;
  double to_hz = 40.0;
  double zeta = 0.02;
  // Product of a mode's input and output gains, times its frequency (rad/s):
  // g c = coupling * w, so every mode peaks at coupling / (2 zeta) in y/u.
  double coupling = 1.0;
  std::vector<std::string> inputs = {"dlat", "dlon"};
  std::vector<std::string> outputs = {"p", "q"};
};

inline StateSpace with_structural_modes(const StateSpace& model, const StructuralModes& m) {
  const int n0 = model.num_states(), ni = model.num_inputs(), no = model.num_outputs();
  const int n = n0 + 2 * m.count;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n), b = Eigen::MatrixXd::Zero(n, ni),
                  c = Eigen::MatrixXd::Zero(no, n);
  a.topLeftCorner(n0, n0) = model.a();
  b.topRows(n0) = model.b();
  c.leftCols(n0) = model.c();
  Channels states = model.states();
  for (int i = 0; i < m.count; ++i) {
    const double f = m.count == 1 ? m.from_hz
                                  : m.from_hz * std::pow(m.to_hz / m.from_hz,
                                                         static_cast<double>(i) / (m.count - 1));
    const double w = kTwoPi * f;
    const int e = n0 + 2 * i;  // eta_i, then eta_i'
    a(e, e + 1) = 1.0;
    a(e + 1, e) = -w * w;
    a(e + 1, e + 1) = -2.0 * m.zeta * w;
    const double g = std::sqrt(m.coupling * w);
    for (std::size_t j = 0; j < m.inputs.size(); ++j) {
      const double sign = (i + static_cast<int>(j)) % 2 == 0 ? 1.0 : -1.0;
      b(e + 1, model.input_index(m.inputs[j])) = sign * g;
    }
    for (std::size_t k = 0; k < m.outputs.size(); ++k) {
      c(model.output_index(m.outputs[k]), e + 1) = g;
    }
    states.push_back({"eta" + std::to_string(i + 1), ""});
    states.push_back({"eta" + std::to_string(i + 1) + "_rate", "1/s"});
  }
  return StateSpace(a, b, c, model.d(), model.sample_time(), states, model.inputs(),
                    model.outputs());
}

}  // namespace aerotune::testing
