// LU factorisation of H - s I for a real upper Hessenberg H and a complex
// shift s, with partial pivoting, in O(n^2).
//
// In a Hessenberg matrix only rows k and k + 1 hold nonzeros in column k, so
// each elimination step chooses between two adjacent rows and updates one.
// Used for inverse iteration on a matrix reduced once to Hessenberg form:
// each shifted solve then costs O(n^2) instead of a dense O(n^3) LU.
#pragma once

#include <Eigen/Dense>

#include <complex>
#include <vector>

namespace aerotune {

class HessenbergLu {
 public:
  // Factorises H - shift I. Only the upper Hessenberg part of `h` is read.
  // An exactly singular factor leaves a zero on U's diagonal: the solves then
  // give non-finite values, as a singular system should.
  void compute(const Eigen::MatrixXd& h, std::complex<double> shift);
  // x := (H - shift I)^-1 x.
  void solve_in_place(Eigen::VectorXcd& x) const;
  // x := (H - shift I)^-H x (the conjugate transpose: left vectors).
  void solve_adjoint_in_place(Eigen::VectorXcd& x) const;
  Eigen::Index size() const { return u_.rows(); }

 private:
  Eigen::MatrixXcd u_;            // U in the upper triangle
  Eigen::VectorXcd l_;            // l_(k): multiplier of step k (row k+1 -= l_(k) row k)
  std::vector<char> swapped_;     // step k swapped rows k and k+1 first
};

}  // namespace aerotune
