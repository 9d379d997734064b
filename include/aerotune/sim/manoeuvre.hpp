// Test manoeuvres as command sequences for the hybrid simulation: step,
// doublet, 3-2-1-1 and an arbitrary command read from CSV, on any loop's
// command signal.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/diagram.hpp"

namespace aerotune {

enum class ManoeuvreKind {
  kStep,     // 0 before start, +A from start on
  kDoublet,  // +A for T, then -A for T, then 0 (as flown: e.g. +-5 or +-15 deg, T = 1 s)
  k3211,     // +A for 3T, -A for 2T, +A for T, -A for T, then 0
  kTable,    // `table` (t, value), linearly interpolated, end values held outside it
};

struct Manoeuvre {
  ManoeuvreKind kind = ManoeuvreKind::kStep;
  double amplitude = 0.0;    // A, in the command's units (rad for an angle command)
  double start = 1.0;        // s, >= 0: when the first pulse begins (not used by kTable)
  double pulse_width = 1.0;  // T (s), > 0 (doublet, 3-2-1-1)
  // kTable: points (t s, value), t strictly increasing, at least one point.
  std::vector<std::pair<double, double>> table;

  // Throws InputError naming the bad field.
  void validate() const;
  // The command at time t (s). Pulses switch at their edge: the value at an
  // edge is the new one (right-continuous), to within 1e-9 s.
  double value(double t) const;
};

// The exogenous input sequence (samples x diagram.inputs) for manoeuvre `m`
// on the command signal of loop `axis` (every other input zero), sampled at
// t_k = k diagram.sample_time, k = 0..samples-1. Throws InputError for an
// unknown axis (with did-you-mean) or a loop whose command is not an input.
Eigen::MatrixXd manoeuvre_inputs(const Diagram& diagram, const std::string& axis,
                                 const Manoeuvre& m, int samples);

}  // namespace aerotune
