#include "aerotune/ident/mimo_conditioning.hpp"

#include <cmath>
#include <limits>

namespace aerotune {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::MatrixXcd submatrix(const Eigen::MatrixXcd& g, const std::vector<int>& rows,
                           const std::vector<int>& cols) {
  Eigen::MatrixXcd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < cols.size(); ++j) m(i, j) = g(rows[i], cols[j]);
  return m;
}

double error_from(double multiple, double partial, double degrees) {
  if (!(degrees > 0.0) || !(partial > 0.0)) return kInf;
  return std::sqrt(std::max(0.0, 1.0 - multiple) / (partial * 2.0 * degrees));
}

}  // namespace

double ordinary_coherence(const Eigen::MatrixXcd& g, int a, int b) {
  const double gaa = g(a, a).real(), gbb = g(b, b).real();
  if (!(gaa > 0.0) || !(gbb > 0.0)) return kNaN;
  return std::min(1.0, std::norm(g(a, b)) / (gaa * gbb));
}

double siso_random_error(double coherence, double averages) {
  return error_from(coherence, coherence, averages);
}

ConditionedResponse condition_on_inputs(const Eigen::MatrixXcd& g, const std::vector<int>& inputs,
                                        const std::vector<int>& outputs, double averages) {
  const Eigen::Index nu = static_cast<Eigen::Index>(inputs.size());
  const Eigen::Index ny = static_cast<Eigen::Index>(outputs.size());
  ConditionedResponse r;
  r.h = Eigen::MatrixXcd::Constant(nu, ny, {kNaN, kNaN});
  r.partial_coherence = Eigen::MatrixXd::Constant(nu, ny, kNaN);
  r.multiple_coherence = Eigen::VectorXd::Constant(ny, kNaN);
  r.random_error = Eigen::MatrixXd::Constant(nu, ny, kNaN);
  r.error_variance = Eigen::MatrixXd::Constant(nu, ny, kNaN);
  const Eigen::MatrixXcd guu = submatrix(g, inputs, inputs);
  const Eigen::MatrixXcd guy = submatrix(g, inputs, outputs);
  // Guu is Hermitian positive semi-definite; a pivoted LU reports rank.
  const Eigen::FullPivLU<Eigen::MatrixXcd> lu(guu);
  if (lu.rank() < nu || !(guu.diagonal().real().minCoeff() > 0.0)) return r;
  r.h = lu.solve(guy);
  const double degrees = averages - static_cast<double>(nu) + 1.0;
  for (Eigen::Index j = 0; j < ny; ++j) {
    const double gyy = g(outputs[j], outputs[j]).real();
    if (!(gyy > 0.0)) continue;
    const std::complex<double> explained = guy.col(j).dot(r.h.col(j));  // Guy^H Guu^-1 Guy
    r.multiple_coherence(j) = std::clamp(explained.real() / gyy, 0.0, 1.0);
  }
  for (Eigen::Index i = 0; i < nu; ++i) {
    // The other inputs r: G_ab.r = G_ab - G_ar G_rr^-1 G_rb for a, b in {u_i, y_j}.
    std::vector<int> rest;
    for (Eigen::Index k = 0; k < nu; ++k)
      if (k != i) rest.push_back(inputs[k]);
    const int ui = inputs[i];
    double gii = g(ui, ui).real();
    Eigen::MatrixXcd rr_inv_ri, rr_inv_ry;
    if (!rest.empty()) {
      const Eigen::MatrixXcd grr = submatrix(g, rest, rest);
      const Eigen::FullPivLU<Eigen::MatrixXcd> lr(grr);
      rr_inv_ri = lr.solve(submatrix(g, rest, {ui}));
      rr_inv_ry = lr.solve(submatrix(g, rest, outputs));
      gii -= (submatrix(g, {ui}, rest) * rr_inv_ri)(0, 0).real();
    }
    for (Eigen::Index j = 0; j < ny; ++j) {
      const int yj = outputs[j];
      std::complex<double> giy = g(ui, yj);
      double gyy = g(yj, yj).real();
      if (!rest.empty()) {
        giy -= (submatrix(g, {ui}, rest) * rr_inv_ry.col(j))(0, 0);
        gyy -= (submatrix(g, {yj}, rest) * rr_inv_ry.col(j))(0, 0).real();
      }
      if (!(gii > 0.0) || !(gyy > 0.0)) continue;
      const double partial = std::clamp(std::norm(giy) / (gii * gyy), 0.0, 1.0);
      r.partial_coherence(i, j) = partial;
      const double multiple = nu == 1 ? partial : r.multiple_coherence(j);
      r.random_error(i, j) = error_from(multiple, partial, degrees);
      r.error_variance(i, j) =
          degrees > 0.0 ? std::max(0.0, 1.0 - multiple) * gyy / (gii * degrees) : kInf;
    }
  }
  return r;
}

}  // namespace aerotune
