// Fit models written as lists of terms for the ident tests and benchmarks:
// an entry of A, B, C or D is a sum of terms c * p[num] / p[den] (num or
// den -1 for none), enough for stability derivatives and the X/tau
// entries of explicit flapping, with derivatives by hand.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "aerotune/ident/fit_model.hpp"

namespace aerotune::testing {

struct ModelTerm {
  char matrix = 'A';  // 'A', 'B', 'C', 'D'
  int row = 0, col = 0;
  double coefficient = 1.0;
  int num = -1, den = -1;
};

struct TermModel {
  int states = 0;
  std::vector<std::string> inputs, outputs;
  std::vector<FitParameter> parameters;
  std::vector<ModelTerm> terms;
  std::vector<int> input_delays;

  int parameter(const std::string& name) const {
    for (std::size_t k = 0; k < parameters.size(); ++k) {
      if (parameters[k].name == name) return static_cast<int>(k);
    }
    return -1;
  }
};

namespace detail {
inline Eigen::MatrixXd& pick(ModelMatrices& m, char matrix) {
  return matrix == 'A' ? m.a : matrix == 'B' ? m.b : matrix == 'C' ? m.c : m.d;
}
inline ModelMatrices zeros(const TermModel& t) {
  const auto n = t.states;
  const auto nu = static_cast<int>(t.inputs.size());
  const auto ny = static_cast<int>(t.outputs.size());
  return {Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, nu), Eigen::MatrixXd::Zero(ny, n),
          Eigen::MatrixXd::Zero(ny, nu)};
}
}  // namespace detail

// The FitModel of `t` (which it copies).
inline FitModel fit_model(const TermModel& t) {
  FitModel m;
  m.inputs = t.inputs;
  m.outputs = t.outputs;
  m.parameters = t.parameters;
  m.input_delays = t.input_delays;
  m.matrices = [t](const Eigen::VectorXd& p) {
    ModelMatrices out = detail::zeros(t);
    for (const ModelTerm& term : t.terms) {
      double v = term.coefficient;
      if (term.num >= 0) v *= p[term.num];
      if (term.den >= 0) v /= p[term.den];
      detail::pick(out, term.matrix)(term.row, term.col) += v;
    }
    return out;
  };
  m.derivative = [t](const Eigen::VectorXd& p, int k) {
    ModelMatrices out = detail::zeros(t);
    for (const ModelTerm& term : t.terms) {
      const double num = term.num >= 0 ? p[term.num] : 1.0;
      const double den = term.den >= 0 ? p[term.den] : 1.0;
      double d = 0.0;
      if (term.num == k) d += term.coefficient / den;
      if (term.den == k) d -= term.coefficient * num / (den * den);
      detail::pick(out, term.matrix)(term.row, term.col) += d;
    }
    return out;
  };
  return m;
}

// A roll-yaw model with explicit flapping and a delay on the pedal:
//   p' = Lb b,   b' = -p - b/tau_f + Blat/tau_f dlat,
//   r' = Np p + Nr r + Nped dped(t - tau_ped);   outputs p, r.
// 7 parameters, all free, at their true values; every one determined by
// p/dlat, r/dped and r/dlat.
inline TermModel roll_yaw_model() {
  TermModel t;
  t.states = 3;  // p b r
  t.inputs = {"dlat", "dped"};
  t.outputs = {"p", "r"};
  t.parameters = {{"Lb", 160.0}, {"tau_f", 0.05}, {"Blat", 0.14}, {"Np", -3.5},
                  {"Nr", -4.0},  {"Nped", 33.0},  {"tau_ped", 0.02}};
  t.parameters[1].lower = 1e-3;
  const int lb = 0, tau = 1, blat = 2, np = 3, nr = 4, nped = 5;
  t.terms = {
      {'A', 0, 1, 1.0, lb, -1},   {'A', 1, 0, -1.0, -1, -1},    {'A', 1, 1, -1.0, -1, tau},
      {'B', 1, 0, 1.0, blat, tau}, {'A', 2, 0, 1.0, np, -1},      {'A', 2, 2, 1.0, nr, -1},
      {'B', 2, 1, 1.0, nped, -1}, {'C', 0, 0, 1.0, -1, -1},     {'C', 1, 2, 1.0, -1, -1},
  };
  t.input_delays = {-1, 6};
  return t;
}

}  // namespace aerotune::testing
