#include "aerotune/lti/pade_delay.hpp"

#include <fmt/format.h>

#include <set>
#include <utility>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

constexpr int kMaxOrder = 8;

MatrixExpression scaled(MatrixExpression e, double factor) {
  for (ExpressionTerm& t : e.terms) t.coefficient *= factor;
  return e;
}

// coefficient / tau as one term.
MatrixExpression over_delay(double coefficient, int tau) {
  MatrixExpression e;
  ExpressionTerm t;
  t.coefficient = coefficient;
  t.factors.push_back({tau, 1.0, true});
  e.terms.push_back(std::move(t));
  return e;
}

ParametricStateSpace with_one_delay(const ParametricStateSpace& model, const InputDelay& delay) {
  const StateSpace& nominal = model.nominal();
  const StateSpace pade = pade_delay(delay.order);
  const int n = nominal.num_states(), m = nominal.num_inputs(), p = nominal.num_outputs();
  const int k = delay.order, j = delay.input, tau = delay.parameter;
  const Eigen::MatrixXd& a0 = pade.a();
  const Eigen::MatrixXd& b0 = pade.b();
  const Eigen::MatrixXd& c0 = pade.c();
  const double d0 = pade.d()(0, 0);

  // The constant part: every entry not given by an expression, as the
  // nominal model has it (expressions overwrite their own entries).
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n + k, n + k), b = Eigen::MatrixXd::Zero(n + k, m);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(p, n + k), d = nominal.d();
  a.topLeftCorner(n, n) = nominal.a();
  b.topRows(n) = nominal.b();
  c.leftCols(n) = nominal.c();
  // x' = A x + B_j y_d + ...,  y_d = C0 z + D0 u_j:  B_j moves to B_j C0 (into A) and B_j D0.
  for (int r = 0; r < n; ++r) {
    a.block(r, n, 1, k) = nominal.b()(r, j) * c0;
    b(r, j) = nominal.b()(r, j) * d0;
  }
  for (int o = 0; o < p; ++o) {
    c.block(o, n, 1, k) = nominal.d()(o, j) * c0;
    d(o, j) = nominal.d()(o, j) * d0;
  }
  std::vector<MatrixEntry> entries;
  for (const MatrixEntry& e : model.entries()) {
    if (e.matrix == ModelMatrix::kB && e.col == j) {
      for (int l = 0; l < k; ++l) {
        if (c0(0, l) != 0.0) entries.push_back({ModelMatrix::kA, e.row, n + l, scaled(e.expression, c0(0, l))});
      }
      entries.push_back({ModelMatrix::kB, e.row, j, scaled(e.expression, d0)});
    } else if (e.matrix == ModelMatrix::kD && e.col == j) {
      for (int l = 0; l < k; ++l) {
        if (c0(0, l) != 0.0) entries.push_back({ModelMatrix::kC, e.row, n + l, scaled(e.expression, c0(0, l))});
      }
      entries.push_back({ModelMatrix::kD, e.row, j, scaled(e.expression, d0)});
    } else {
      entries.push_back(e);
    }
  }
  for (int r = 0; r < k; ++r) {
    for (int l = 0; l < k; ++l) {
      if (a0(r, l) != 0.0) entries.push_back({ModelMatrix::kA, n + r, n + l, over_delay(a0(r, l), tau)});
    }
    if (b0(r, 0) != 0.0) entries.push_back({ModelMatrix::kB, n + r, j, over_delay(b0(r, 0), tau)});
  }
  Channels states = nominal.states();
  for (int l = 0; l < k; ++l) {
    states.push_back({fmt::format("{}_delay{}", nominal.inputs()[static_cast<std::size_t>(j)].name, l + 1), ""});
  }
  // Values in the constant matrices where an expression sits are
  // overwritten on evaluation; the constant model only has to be valid.
  StateSpace constant(std::move(a), std::move(b), std::move(c), std::move(d), nominal.sample_time(),
                      std::move(states), nominal.inputs(), nominal.outputs());
  return ParametricStateSpace(model.parameters(), std::move(constant), std::move(entries));
}

}  // namespace

StateSpace pade_delay(int order) {
  if (order < 1 || order > kMaxOrder) {
    throw InputError(fmt::format("Padé order {} is not in [1, {}]", order, kMaxOrder));
  }
  // c_k by the recurrence c_0 = 1, c_k = c_{k-1} (N - k + 1) / (k (2N - k + 1)).
  std::vector<double> coefficient(static_cast<std::size_t>(order) + 1, 1.0);
  for (int k = 1; k <= order; ++k) {
    coefficient[k] = coefficient[k - 1] * (order - k + 1) / (static_cast<double>(k) * (2 * order - k + 1));
  }
  // Monic denominator: divide by c_N. Numerator b_k = (-1)^k c_k / c_N; D0 = b_N = (-1)^N.
  const double lead = coefficient[order];
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(order, order);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(order, 1);
  Eigen::MatrixXd c(1, order);
  const double d0 = order % 2 == 0 ? 1.0 : -1.0;
  for (int k = 0; k + 1 < order; ++k) a(k, k + 1) = 1.0;
  b(order - 1, 0) = 1.0;
  for (int k = 0; k < order; ++k) {
    const double den = coefficient[k] / lead;
    const double num = (k % 2 == 0 ? 1.0 : -1.0) * coefficient[k] / lead;
    a(order - 1, k) = -den;
    c(0, k) = num - den * d0;
  }
  Eigen::MatrixXd d(1, 1);
  d(0, 0) = d0;
  return StateSpace(std::move(a), std::move(b), std::move(c), std::move(d));
}

ParametricStateSpace with_pade_input_delays(const ParametricStateSpace& model,
                                            const std::vector<InputDelay>& delays) {
  std::set<int> seen;
  for (const InputDelay& d : delays) {
    if (d.input < 0 || d.input >= model.nominal().num_inputs()) {
      throw InputError(fmt::format("input delay: input {} of {}", d.input, model.nominal().num_inputs()));
    }
    if (d.parameter < 0 || d.parameter >= model.num_parameters()) {
      throw InputError(fmt::format("input delay: parameter {} of {}", d.parameter, model.num_parameters()));
    }
    if (!seen.insert(d.input).second) {
      throw InputError(fmt::format("input delay: input '{}' is delayed twice",
                                   model.nominal().inputs()[static_cast<std::size_t>(d.input)].name));
    }
  }
  ParametricStateSpace out = model;
  for (const InputDelay& d : delays) out = with_one_delay(out, d);
  return out;
}

}  // namespace aerotune
