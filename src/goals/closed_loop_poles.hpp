// The eigenvalues of each model's union closed-loop A and their parameter
// derivatives.
//
// A permuted to block triangular form by the strongly connected components
// of its pattern has the diagonal blocks' eigenvalues: the command and
// feedforward filters sit outside the loops, so the QR iteration (n^3) runs
// on the loops' blocks alone. An eigenvalue's derivative w^H dA v / (w^H v)
// comes from its right and left eigenvectors by inverse iteration on its own
// block in Hessenberg form (on the whole A when a parameter at exactly 0
// leaves a dA entry between blocks off A's pattern). Around a large plant
// the loop's poles come from its small determinant instead, O(n) per pole
// (lti/loop_poles.hpp), and their derivatives from its eigenvectors.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "aerotune/goals/goal_context.hpp"
#include "goals/closed_loop_realization.hpp"

namespace aerotune::goals_detail {

class ClosedLoopPoles {
 public:
  // structured: around a large plant, the poles from the loop's small
  // determinant (lti/loop_poles.hpp) where it applies.
  ClosedLoopPoles(const Architecture& architecture, int num_tunables,
                  ClosedLoopRealizations& loops, const long long& version, bool structured);
  ~ClosedLoopPoles();

  void reset();
  const ClosedLoopEigen& eigen(int model);
  // Every eigenvalue inside the unit circle (after eigen(model)).
  bool stable(int model);
  // d z / d tunables of eigenvalue `index`; false (gradient zero) when
  // w^H v vanishes (a defective or nearly repeated eigenvalue).
  bool derivative(int model, int index, Eigen::VectorXcd& dz);

 private:
  struct PerModel;
  const Architecture& architecture_;
  int num_tunables_;
  ClosedLoopRealizations& loops_;
  const long long& version_;
  std::vector<PerModel> models_;
};

}  // namespace aerotune::goals_detail
