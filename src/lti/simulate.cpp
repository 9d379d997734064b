#include "aerotune/lti/simulate.hpp"

#include <fmt/format.h>

#include "aerotune/core/error.hpp"

namespace aerotune {

SimulationResult simulate(const StateSpace& sys, const Eigen::MatrixXd& u,
                          const Eigen::VectorXd& x0) {
  if (!sys.is_discrete()) {
    throw InputError("simulate: the system is continuous; discretise it first");
  }
  const int n = sys.num_states();
  if (u.cols() != sys.num_inputs()) {
    throw InputError(fmt::format("simulate: input sequence has {} columns, the system has {} inputs",
                                 u.cols(), sys.num_inputs()));
  }
  if (x0.size() != 0 && x0.size() != n) {
    throw InputError(
        fmt::format("simulate: initial state has {} entries, the system has {} states", x0.size(), n));
  }
  const Eigen::Index steps = u.rows();
  SimulationResult result;
  result.t = Eigen::VectorXd::LinSpaced(steps, 0.0, static_cast<double>(steps - 1));
  result.t *= sys.sample_time();
  result.y.resize(steps, sys.num_outputs());
  result.x.resize(steps, n);
  Eigen::VectorXd x = x0.size() == 0 ? Eigen::VectorXd::Zero(n) : x0;
  Eigen::VectorXd next(n);
  for (Eigen::Index k = 0; k < steps; ++k) {
    result.x.row(k) = x.transpose();
    result.y.row(k).noalias() = (sys.c() * x + sys.d() * u.row(k).transpose()).transpose();
    next.noalias() = sys.a() * x;
    next.noalias() += sys.b() * u.row(k).transpose();
    x.swap(next);
  }
  return result;
}

namespace {

Eigen::MatrixXd unit_input(const StateSpace& sys, int input, int steps, const char* what) {
  if (input < 0 || input >= sys.num_inputs()) {
    throw InputError(fmt::format("{}: input index {} out of range (the system has {} inputs)",
                                 what, input, sys.num_inputs()));
  }
  if (steps < 0) throw InputError(fmt::format("{}: steps = {} must be >= 0", what, steps));
  return Eigen::MatrixXd::Zero(steps, sys.num_inputs());
}

}  // namespace

SimulationResult step_response(const StateSpace& sys, int input, int steps) {
  Eigen::MatrixXd u = unit_input(sys, input, steps, "step_response");
  u.col(input).setOnes();
  return simulate(sys, u);
}

SimulationResult impulse_response(const StateSpace& sys, int input, int steps) {
  Eigen::MatrixXd u = unit_input(sys, input, steps, "impulse_response");
  if (steps > 0) u(0, input) = 1.0;
  return simulate(sys, u);
}

}  // namespace aerotune
