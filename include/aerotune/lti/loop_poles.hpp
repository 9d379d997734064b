// The poles of a loop closed around a large plant, without a dense
// eigen-decomposition of the closed loop.
//
// The plant (A, B, C) is reduced once: its decoupled blocks
// (state_blocks.hpp) in real modal form, so that P(z) = C (zI - A)^-1 B
// and dP/dz cost O(n) at any point. A closed loop around it couples to the
// plant's states only through the plant's inputs and outputs. Its states
// are split three ways: p, the plant's modal states; r, the states on a
// cycle through p (the loop's part of the controller, and any plant block
// not in modal form); o, the rest (command and feedforward filters, which
// the loop does not feed back), whose eigenvalues are their own block's
// (the matrix is block triangular between o and the others). Then
//   A_cl(r + p) = [[W, Z C], [B Y, A + B X C]]
// for some X, Y, Z, which are recovered by least squares (the split is
// refused when they do not reproduce A_cl), and
//   det(zI - A_cl(r + p)) = det(zI - A) det(zI - W) det(I - K(z) P(z)),
//   K(z) = X + Y (zI - W)^-1 Z,
// the return-difference identity. Every root is found at once by the
// Ehrlich-Aberth iteration on it (O. Aberth, Math. Comp. 27, 1973;
// D. A. Bini, Numer. Algorithms 13, 1996), started from the open-loop
// poles: each sweep costs O(n) per root, where the dense QR iteration
// costs O(n^3) in all. The eigenvectors, for eigenvalue derivatives and
// for which channel shows a pole, come from the null vectors of the small
// I - K P.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <memory>
#include <vector>

#include "aerotune/lti/state_space.hpp"

namespace aerotune {

struct LoopPolesSummary {
  int sweeps = 0;            // Aberth sweeps over every root
  double largest_step = 0;   // the last sweep's largest |correction| / max(1, |z|)
};

class LoopPoles {
 public:
  // Reduces `plant` (discrete or continuous; poles are in its plane).
  explicit LoopPoles(const StateSpace& plant);
  ~LoopPoles();
  LoopPoles(const LoopPoles& other);
  LoopPoles& operator=(const LoopPoles&) = delete;

  // The plant size (modal states) from which this path beats the dense QR
  // iteration on the closed loop (bench_tune's BM_StructuralEvaluation).
  static constexpr int kWorthwhileStates = 150;
  bool worthwhile() const { return num_modal_states() >= kWorthwhileStates; }

  int num_plant_states() const;
  // The plant's states in modal form (the rest go with the controller's).
  int num_modal_states() const;

  // Takes the closed loop `a_cl`, whose states [first, first + n) are the
  // plant's. False when A_cl does not have the structure above (then use
  // the dense path).
  bool set_loop(const Eigen::MatrixXd& a_cl, int first);

  // Every eigenvalue of the loop (after set_loop), started from `starts`
  // when it has one per state (the last evaluation's poles), else from the
  // open-loop poles. False when the iteration did not converge.
  bool eigenvalues(Eigen::VectorXcd& values, const Eigen::VectorXcd& starts = Eigen::VectorXcd(),
                   LoopPolesSummary* summary = nullptr) const;

  // The right and left eigenvectors of A_cl at its simple eigenvalue z (in
  // A_cl's state order): A_cl v = z v, w^H A_cl = z w^H. kLoop: exact.
  // kOutside: z is an eigenvalue of the o block; v and w are its block's,
  // zero elsewhere (exact for w^H dA v when dA has no entry between o and
  // the other states off A_cl's pattern). kNone: I - K P is not singular
  // to working precision at z.
  enum class Eigenvectors { kNone, kLoop, kOutside };
  Eigenvectors eigenvectors(std::complex<double> z, Eigen::VectorXcd& right,
                            Eigen::VectorXcd& left) const;
  // The o states (A_cl indices, ascending), after set_loop.
  const std::vector<int>& outside_states() const;

  // out = A_cl x in the reduced form (after set_loop), O(n) for a plant of
  // small decoupled blocks where the dense product is O(n^2): for step
  // simulations of the loop. As exact as structure_residual() says.
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
  // How far X, Y, Z miss A_cl's blocks, relative to their size (rounding:
  // ~1e-16).
  double structure_residual() const;

 private:
  struct Plant;
  struct Loop;
  std::shared_ptr<const Plant> plant_;  // shared by copies: fixed once built
  std::unique_ptr<Loop> loop_;
};

}  // namespace aerotune
