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

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/lti/state_space.hpp"
#include "aerotune/problem/tuning_spec.hpp"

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

// The modes that make an R-50 model (14 states) a plant of `states` states
// (14 + 2 k): k modes over 12-40 Hz, zeta 0.02, their coupling shared so
// that the modes together weigh as twenty of coupling 0.2 would, whatever
// their number (below the 0.5 that makes the spec's start unstable).
inline StructuralModes structural_modes_for_states(int states, int base_states = 14) {
  StructuralModes m;
  m.count = (states - base_states) / 2;
  m.coupling = m.count > 0 ? 0.2 * 20.0 / m.count : 0.0;
  return m;
}

// The reference spec with every model grown to `states` states.
inline TuningSpec spec_with_states(const TuningSpec& reference, int states) {
  TuningSpec spec = reference;
  for (SpecModel& m : spec.models) {
    const StructuralModes modes = structural_modes_for_states(states, m.model.system.num_states());
    if (modes.count > 0) m.model.system = with_structural_modes(m.model.system, modes);
  }
  return spec;
}

// `sys` as a model file (docs/model-format.md), every number written so
// that it reads back exactly.
inline std::string model_file_text(const StateSpace& sys, const std::string& name,
                                   const std::string& description) {
  std::string out = fmt::format(
      "format: aerotune-model/1\nname: {}\nmetadata:\n  description: \"{}\"\nsample_time: {}\n",
      name, description, sys.sample_time());
  const auto channels = [&out](const char* key, const Channels& list) {
    out += fmt::format("{}:\n", key);
    for (const Channel& c : list) out += fmt::format("  - {{name: {}, unit: \"{}\"}}\n", c.name, c.unit);
  };
  channels("states", sys.states());
  channels("inputs", sys.inputs());
  channels("outputs", sys.outputs());
  const auto matrix = [&out](const char* key, const Eigen::MatrixXd& m) {
    out += fmt::format("{}:\n", key);
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      out += "  - [";
      for (Eigen::Index j = 0; j < m.cols(); ++j) out += fmt::format(j == 0 ? "{}" : ", {}", m(i, j));
      out += "]\n";
    }
  };
  matrix("A", sys.a());
  matrix("B", sys.b());
  matrix("C", sys.c());
  matrix("D", sys.d());
  return out;
}

// The text of `reference_spec_text` (specs/r50-inner-loop.yaml) with its
// models: list replaced by the one model file `model_file` (a path
// relative to where the spec is written).
inline std::string spec_text_around(std::string reference_spec_text, const std::string& name,
                                    const std::string& model_file) {
  const std::size_t from = reference_spec_text.find("models:\n");
  const std::size_t to = reference_spec_text.find("\n\n", from);
  reference_spec_text.replace(from, to - from,
                              fmt::format("models:\n  - {{name: {}, file: {}}}", name, model_file));
  return reference_spec_text;
}

}  // namespace aerotune::testing
