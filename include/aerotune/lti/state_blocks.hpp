// A state matrix split by its nonzero pattern, so that work on a large
// plant is done on its small blocks:
// - decoupled blocks: the weakly connected components of A's pattern. A
//   is block diagonal in them (no entry couples two blocks), so its
//   eigenvalues, its exponential and its resolvent (sI - A)^-1 are the
//   blocks' own. A structural model in modal coordinates, coupled to the
//   rigid body only through its inputs and outputs, splits into one block
//   per mode;
// - strongly connected blocks: the strongly connected components. In an
//   order that follows the edges A is block triangular, so its eigenvalues
//   are the diagonal blocks' (a finer split than the decoupled one).
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace aerotune {

// The states of each block in ascending order; the blocks ordered by their
// first state. Every state is in exactly one block.
using StateBlocks = std::vector<std::vector<int>>;

// The weakly connected components of A's pattern (A square). O(n^2).
StateBlocks decoupled_blocks(const Eigen::MatrixXd& a);

// The strongly connected components of A's pattern (A square). O(n^2).
StateBlocks strongly_connected_blocks(const Eigen::MatrixXd& a);

// The eigenvalues of A, by the real Schur form of each strongly connected
// block alone (a 1 x 1 block is its entry): the eigenvalues of the dense
// A to its rounding, in O(sum of the blocks' cubes). Ordered block by
// block. NumericalError when a block's QR iteration does not converge.
Eigen::VectorXcd eigenvalues_by_blocks(const Eigen::MatrixXd& a);

}  // namespace aerotune
