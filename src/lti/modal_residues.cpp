#include "lti/modal_residues.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <cmath>

namespace aerotune::lti_detail {

bool append_modal_residues(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                           const Eigen::MatrixXd& c, double max_condition,
                           std::vector<ModalTerm>& terms, Eigen::MatrixXd& residues) {
  const Eigen::Index n = a.rows();
  const Eigen::EigenSolver<Eigen::MatrixXd> eigen(a, true);
  if (eigen.info() != Eigen::Success) return false;
  // A V = V M with M real block diagonal: [u v; -v u] for a pair u +- j v.
  Eigen::MatrixXd v = eigen.pseudoEigenvectors();
  const Eigen::MatrixXd blocks = eigen.pseudoEigenvalueMatrix();
  // Unit columns for the condition number; a pair's two columns (the real
  // and imaginary parts of one eigenvector) by one factor, keeping its block.
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index width = (j + 1 < n && blocks(j, j + 1) != 0.0) ? 2 : 1;
    const double norm = v.middleCols(j, width).norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return false;
    v.middleCols(j, width) /= norm;
    j += width - 1;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(v);
  const Eigen::VectorXd sigma = svd.singularValues();
  if (!(sigma(n - 1) > 0.0) || !(sigma(0) <= max_condition * sigma(n - 1))) return false;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(v);
  const Eigen::MatrixXd vinv_b = lu.solve(b);  // rows: each mode's input direction
  const Eigen::MatrixXd c_v = c * v;           // columns: its output direction
  const Eigen::Index pm = c.rows() * b.cols();
  const Eigen::Index offset = residues.cols();
  Eigen::MatrixXd block(pm, n);
  const auto residue = [&](Eigen::Index col, const Eigen::MatrixXd& r) {
    block.col(col) = r.reshaped();
    return r.cwiseAbs().maxCoeff();
  };
  std::vector<ModalTerm> added;
  for (Eigen::Index i = 0; i < n; ++i) {
    ModalTerm mode;
    mode.re = blocks(i, i);
    mode.first = static_cast<int>(offset + i);
    if (i + 1 < n && blocks(i, i + 1) != 0.0) {
      // ((s - u) N1 + N2) / ((s - u)^2 + v^2), N1 = c1 b1' + c2 b2', N2 = v (c1 b2' - c2 b1').
      mode.pair = true;
      mode.im = blocks(i, i + 1);
      const auto c1 = c_v.col(i), c2 = c_v.col(i + 1);
      const auto b1 = vinv_b.row(i), b2 = vinv_b.row(i + 1);
      mode.size1 = residue(i, c1 * b1 + c2 * b2);
      mode.size2 = residue(i + 1, mode.im * (c1 * b2 - c2 * b1));
      ++i;
    } else {
      mode.size1 = residue(i, c_v.col(i) * vinv_b.row(i));
    }
    if (!std::isfinite(mode.re) || !std::isfinite(mode.im) || !std::isfinite(mode.size1) ||
        !std::isfinite(mode.size2)) {
      return false;
    }
    added.push_back(mode);
  }
  residues.conservativeResize(pm, offset + n);
  residues.rightCols(n) = block;
  terms.insert(terms.end(), added.begin(), added.end());
  return true;
}

}  // namespace aerotune::lti_detail
