#include "blocks/discretization_derivatives.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

namespace aerotune::blocks_detail {

namespace {

// dA..dD with empty entries replaced by zeros of the right shape.
RealizationDerivative filled(const RealizationDerivative& d, Eigen::Index n, Eigen::Index m,
                             Eigen::Index p) {
  RealizationDerivative f;
  f.da = d.da.size() ? d.da : Eigen::MatrixXd::Zero(n, n);
  f.db = d.db.size() ? d.db : Eigen::MatrixXd::Zero(n, m);
  f.dc = d.dc.size() ? d.dc : Eigen::MatrixXd::Zero(p, n);
  f.dd = d.dd.size() ? d.dd : Eigen::MatrixXd::Zero(p, m);
  return f;
}

}  // namespace

DiscreteRealization zoh_with_derivatives(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                         const Eigen::MatrixXd& c, const Eigen::MatrixXd& d,
                                         double ts,
                                         const std::vector<RealizationDerivative>& continuous) {
  const Eigen::Index n = a.rows(), m = b.cols(), p = c.rows(), size = n + m;
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(size, size);
  augmented.topLeftCorner(n, n) = a * ts;
  augmented.topRightCorner(n, m) = b * ts;
  const Eigen::MatrixXd e = augmented.exp();

  DiscreteRealization r;
  r.a = e.topLeftCorner(n, n);
  r.b = e.topRightCorner(n, m);
  r.c = c;
  r.d = d;
  r.derivatives.reserve(continuous.size());
  for (const auto& raw : continuous) {
    const RealizationDerivative dc = filled(raw, n, m, p);
    RealizationDerivative dd;
    dd.dc = dc.dc;
    dd.dd = dc.dd;
    if (dc.da.isZero(0.0) && dc.db.isZero(0.0)) {
      dd.da = Eigen::MatrixXd::Zero(n, n);
      dd.db = Eigen::MatrixXd::Zero(n, m);
    } else {
      // Frechet derivative of expm at `augmented` in direction d(augmented).
      Eigen::MatrixXd block = Eigen::MatrixXd::Zero(2 * size, 2 * size);
      block.topLeftCorner(size, size) = augmented;
      block.bottomRightCorner(size, size) = augmented;
      block.block(0, size, n, n) = dc.da * ts;
      block.block(0, size + n, n, m) = dc.db * ts;
      const Eigen::MatrixXd f = block.exp();
      dd.da = f.block(0, size, n, n);
      dd.db = f.block(0, size + n, n, m);
    }
    r.derivatives.push_back(std::move(dd));
  }
  return r;
}

DiscreteRealization tustin_with_derivatives(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                            const Eigen::MatrixXd& c, const Eigen::MatrixXd& d,
                                            double k, const std::vector<double>& dk,
                                            const std::vector<RealizationDerivative>& continuous) {
  const Eigen::Index n = a.rows(), m = b.cols(), p = c.rows();
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(k * identity - a);
  const Eigen::MatrixXd w = lu.inverse();
  const Eigen::MatrixXd k_plus_a = k * identity + a;

  DiscreteRealization r;
  r.a = w * k_plus_a;
  r.b = 2.0 * w * b;
  r.c = k * c * w;
  r.d = d + c * w * b;
  r.derivatives.reserve(continuous.size());
  for (std::size_t i = 0; i < continuous.size(); ++i) {
    const RealizationDerivative dc = filled(continuous[i], n, m, p);
    const double dki = dk[i];
    const Eigen::MatrixXd dw = w * (dc.da - dki * identity) * w;
    RealizationDerivative dd;
    dd.da = dw * k_plus_a + w * (dki * identity + dc.da);
    dd.db = 2.0 * (dw * b + w * dc.db);
    dd.dc = dki * c * w + k * (dc.dc * w + c * dw);
    dd.dd = dc.dd + dc.dc * w * b + c * dw * b + c * w * dc.db;
    r.derivatives.push_back(std::move(dd));
  }
  return r;
}

double tustin_constant(double w, double ts, double* dk_dw) {
  if (w == 0.0) {
    if (dk_dw) *dk_dw = 0.0;
    return 2.0 / ts;
  }
  const double half = 0.5 * w * ts;
  const double t = std::tan(half);
  const double s = std::sin(half);
  if (dk_dw) *dk_dw = 1.0 / t - half / (s * s);
  return w / t;
}

}  // namespace aerotune::blocks_detail
