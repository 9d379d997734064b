// The realisation the pi and pid blocks share: one integrator state kept in
// actuator units, with back-calculation anti-windup from the saturation
// excess aw,
//   xI[k+1] = xI[k] + Ts (kI e[k] + kaw aw[k]),
//   u[k]    = kP e[k] + xI[k] (+ kD e_rate[k]),
// inputs (e, [e_rate,] aw), and its exact derivative per gain.
#pragma once

#include <fmt/format.h>

#include <vector>

#include "aerotune/blocks/block.hpp"

namespace aerotune::blocks_detail {

struct IntegratingGains {
  double kp = 0.0, ki = 0.0, kaw = 0.0;
  bool has_rate = false;  // the pid's kD on a second input e_rate
  double kd = 0.0;
  // Each gain's index in the block's parameters (kd: when has_rate).
  int kp_index = 0, ki_index = 0, kd_index = -1, kaw_index = 0;
};

// Why kaw cannot be used at sample time ts ("" when it can): the saturated
// integrator xI[k+1] = (1 - Ts kaw) xI + ... must be stable.
inline std::string antiwindup_problem(double kaw, double ts) {
  if (kaw >= 0.0 && kaw * ts < 2.0) return "";
  return fmt::format(
      "kaw = {} 1/s violates 0 <= kaw < 2/Ts = {} 1/s (the anti-windup loop xI[k+1] = "
      "(1 - Ts kaw) xI + ... must be stable)",
      kaw, 2.0 / ts);
}

inline StateSpace integrating_controller(const IntegratingGains& g, double ts,
                                         const Channels& inputs, const Channels& outputs,
                                         std::vector<RealizationDerivative>& derivatives) {
  const int ni = g.has_rate ? 3 : 2;
  const int aw = ni - 1;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(1, ni), d = Eigen::MatrixXd::Zero(1, ni);
  b(0, 0) = ts * g.ki;
  b(0, aw) = ts * g.kaw;
  d(0, 0) = g.kp;
  derivatives[g.kp_index].dd = Eigen::MatrixXd::Zero(1, ni);
  derivatives[g.kp_index].dd(0, 0) = 1.0;
  derivatives[g.ki_index].db = Eigen::MatrixXd::Zero(1, ni);
  derivatives[g.ki_index].db(0, 0) = ts;
  if (g.has_rate) {
    d(0, 1) = g.kd;
    derivatives[g.kd_index].dd = Eigen::MatrixXd::Zero(1, ni);
    derivatives[g.kd_index].dd(0, 1) = 1.0;
  }
  derivatives[g.kaw_index].db = Eigen::MatrixXd::Zero(1, ni);
  derivatives[g.kaw_index].db(0, aw) = ts;
  return StateSpace(Eigen::MatrixXd::Ones(1, 1), b, Eigen::MatrixXd::Ones(1, 1), d, ts,
                    {{"xI", ""}}, inputs, outputs);
}

}  // namespace aerotune::blocks_detail
