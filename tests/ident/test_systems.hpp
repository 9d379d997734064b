// Known stable closed loops and an independent simulator for the ident tests.
#pragma once

#include <Eigen/Dense>
#include <cmath>

#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune::testing {

// Exact ZOH of 1/(tau s + 1): y(k+1) = a y(k) + (1 - a) u(k), a = exp(-dt/tau).
inline StateSpace first_order(double dt, double tau) {
  const double a = std::exp(-dt / tau);
  Eigen::MatrixXd am(1, 1), bm(1, 1), cm(1, 1), dm(1, 1);
  am << a;
  bm << 1.0 - a;
  cm << 1.0;
  dm << 0.0;
  return StateSpace(am, bm, cm, dm, dt);
}

// ZOH of wn^2 / (s^2 + 2 zeta wn s + wn^2).
inline StateSpace second_order(double dt, double wn, double zeta) {
  Eigen::MatrixXd a(2, 2), b(2, 1), c(1, 2), d(1, 1);
  a << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
  b << 0.0, wn * wn;
  c << 1.0, 0.0;
  d << 0.0;
  return discretize(StateSpace(a, b, c, d), dt);
}

// Roll attitude loop of the Yamaha R-50 in hover (docs/reference/
// r50-hover-model.md, lateral states phi, p, b, d; v and the longitudinal
// coupling left out) closed by dlat = kp (r - phi) + ki int(r - phi) - kd p,
// kp = 3.5, ki = 6, kd = 0.5: 5 states, poles -1.26 .. -20, ~21 % overshoot,
// settles (2 %) in ~2.4 s, with the lightly damped rotor-body mode near
// 12 rad/s. Input "r" (rad), outputs "phi" (rad).
inline StateSpace r50_roll_loop_continuous() {
  const double lb = 166.1, tau_f = 0.04631, bd = 0.7103, blat = 0.1398, dlat = 0.2731,
               tau_s = 0.3415;
  const double kp = 3.5, ki = 6.0, kd = 0.5;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(5, 5);
  // x = [phi, p, b, d, xi], xi' = r - phi
  a(0, 1) = 1.0;
  a(1, 2) = lb;
  a(2, 1) = -1.0;
  a(2, 2) = -1.0 / tau_f;
  a(2, 3) = bd / tau_f;
  a(3, 1) = -1.0;
  a(3, 3) = -1.0 / tau_s;
  a(4, 0) = -1.0;
  Eigen::VectorXd bu(5);
  bu << 0.0, 0.0, blat / tau_f, dlat / tau_s, 0.0;
  Eigen::RowVectorXd k(5);
  k << -kp, -kd, 0.0, 0.0, ki;
  a += bu * k;
  Eigen::MatrixXd b(5, 1);
  b.col(0) = kp * bu;
  b(4, 0) = 1.0;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(1, 5);
  c(0, 0) = 1.0;
  return StateSpace(a, b, c, Eigen::MatrixXd::Zero(1, 1), 0.0,
                    {{"phi", "rad"}, {"p", "rad/s"}, {"b", "rad"}, {"d", "rad"}, {"xi", "rad s"}},
                    {{"r", "rad"}}, {{"phi", "rad"}});
}

inline StateSpace r50_roll_loop(double dt) { return discretize(r50_roll_loop_continuous(), dt); }

// Independent simulation of a discrete SISO channel from rest.
inline Eigen::VectorXd simulate_siso(const StateSpace& sys, const Eigen::VectorXd& u,
                                     int input = 0, int output = 0) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.num_states());
  Eigen::VectorXd y(u.size());
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    y(k) = sys.c().row(output).dot(x) + sys.d()(output, input) * u(k);
    x = (sys.a() * x + sys.b().col(input) * u(k)).eval();
  }
  return y;
}

inline Eigen::VectorXd true_step(const StateSpace& sys, int samples) {
  return simulate_siso(sys, Eigen::VectorXd::Ones(samples));
}

}  // namespace aerotune::testing
