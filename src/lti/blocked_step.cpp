#include "aerotune/lti/blocked_step.hpp"

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"

namespace aerotune {

BlockedStep::BlockedStep(const Eigen::MatrixXd& a, int steps, int outputs)
    : a_(a), steps_(steps) {
  if (a.rows() != a.cols()) throw InputError("blocked step: the state matrix must be square");
  if (steps < 0 || outputs < 1) throw InputError("blocked step: steps must be >= 0 and outputs >= 1");
  block_ = std::max(1, static_cast<int>(std::lround(std::sqrt(steps / (outputs + 1.0)))));
  block_ = std::min(block_, std::max(1, steps));
  // A^L by squaring.
  const Eigen::Index n = a.rows();
  a_block_ = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd power = a, t(n, n);
  for (int e = block_; e > 0; e >>= 1) {
    if (e & 1) {
      t.noalias() = a_block_ * power;
      a_block_.swap(t);
    }
    if (e > 1) {
      t.noalias() = power * power;
      power.swap(t);
    }
  }
}

Eigen::MatrixXd BlockedStep::response(const Eigen::VectorXd& b, const Eigen::MatrixXd& c,
                                      const Eigen::VectorXd& d, double size) const {
  const Eigen::Index n = a_.rows(), p = c.rows(), l = block_;
  if (b.size() != n || c.cols() != n || d.size() != p) {
    throw InputError("blocked step: b, c, d do not match the state matrix");
  }
  // Rows j p .. j p + p - 1 of `ca` are C A^j; of `offset`, C s_j u + d u.
  Eigen::MatrixXd ca(l * p, n);
  Eigen::VectorXd offset(l * p);
  Eigen::MatrixXd power = c, next(p, n);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(n), s_next(n);
  const Eigen::VectorXd bu = b * size, du = d * size;
  for (Eigen::Index j = 0; j < l; ++j) {
    ca.middleRows(j * p, p) = power;
    offset.segment(j * p, p).noalias() = c * s;
    offset.segment(j * p, p) += du;
    next.noalias() = power * a_;
    power.swap(next);
    s_next.noalias() = a_ * s;
    s_next += bu;
    s.swap(s_next);
  }
  Eigen::MatrixXd y(steps_, p);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), x_next(n), block(l * p);
  for (Eigen::Index k = 0; k < steps_; k += l) {
    block.noalias() = ca * x;
    block += offset;
    const Eigen::Index rows = std::min<Eigen::Index>(l, steps_ - k);
    for (Eigen::Index j = 0; j < rows; ++j) y.row(k + j) = block.segment(j * p, p).transpose();
    x_next.noalias() = a_block_ * x;
    x_next += s;  // s_L u
    x.swap(x_next);
  }
  return y;
}

}  // namespace aerotune
