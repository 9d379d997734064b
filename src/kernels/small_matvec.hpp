// y = A x for the small dense matrices of a step simulation and its adjoint
// (tens of states, hundreds of steps).
//
// Each row is summed in column order, y_i = ((a_i0 x_0 + a_i1 x_1) + ...),
// the order of a plain loop (and of Eigen 3.4's column-major product), so
// the result is the same to the last bit on every instruction set. What
// differs is speed:
// all rows' partial sums stay in registers while the columns stream past
// (Eigen's kernel keeps one block of them at a time, and at these sizes its
// bookkeeping costs as much as the arithmetic), and on x86-64 processors
// with AVX the sums run four wide. There is no fused multiply-add, which
// would round differently.
#pragma once

#include <Eigen/Core>

namespace aerotune::kernels {

// y (m) := A x, A m x n column-major with leading dimension lda >= m, x (n).
// y must not overlap A or x.
void small_matvec(Eigen::Index m, Eigen::Index n, const double* a, Eigen::Index lda,
                  const double* x, double* y);

// The same for an Eigen matrix: y (a.rows()) := a x.
inline void small_matvec(const Eigen::MatrixXd& a, const double* x, double* y) {
  small_matvec(a.rows(), a.cols(), a.data(), a.outerStride(), x, y);
}

// The instruction sets the kernel is built for; small_matvec() takes the
// widest the processor has. Named so tests can hold each one against the
// others.
enum class MatvecIsa { kScalar, kSse2, kAvx };
bool small_matvec_available(MatvecIsa isa);
// small_matvec() on one instruction set; it must be available.
void small_matvec(MatvecIsa isa, Eigen::Index m, Eigen::Index n, const double* a,
                  Eigen::Index lda, const double* x, double* y);

}  // namespace aerotune::kernels
