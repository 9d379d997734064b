// Step responses of a discrete system at rest, L samples at a time.
//
// The sample-by-sample recurrence x_{k+1} = A x_k + b u costs n^2 per
// sample for n states however few outputs are wanted. For a constant input
// the samples of a block of L follow from its first state exactly:
//   x_{k+j} = A^j x_k + s_j u,   s_0 = 0, s_{j+1} = A s_j + b,
//   y_{k+j} = (C A^j) x_k + (C s_j + d) u,   j = 0..L-1,
//   x_{k+L} = A^L x_k + s_L u,
// so with C A^j, s_j and A^L computed once a sample costs n^2 / L + p n for
// p outputs. The numbers are those of the recurrence (lti/simulate.hpp) to
// rounding: a product by A^L instead of L products by A.
#pragma once

#include <Eigen/Dense>

namespace aerotune {

class BlockedStep {
 public:
  // For responses of `steps` samples with `outputs` outputs of the state
  // matrix `a` (square): picks L = sqrt(steps / (outputs + 1)), which
  // minimises (steps / L) n^2 + L (outputs + 1) n^2, and forms A^L.
  BlockedStep(const Eigen::MatrixXd& a, int steps, int outputs);

  const Eigen::MatrixXd& a() const { return a_; }
  int steps() const { return steps_; }
  int block() const { return block_; }

  // Outputs y_k = C x_k + d u of the system (a, b, c, d) from x_0 = 0 with
  // u = size for k >= 0: steps() x c.rows(), row k the sample at k Ts.
  Eigen::MatrixXd response(const Eigen::VectorXd& b, const Eigen::MatrixXd& c,
                           const Eigen::VectorXd& d, double size) const;

 private:
  Eigen::MatrixXd a_, a_block_;  // A and A^L
  int steps_ = 0, block_ = 1;
};

}  // namespace aerotune
