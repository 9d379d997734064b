// Frequency response of a state-space system.
//
// Continuous: G(jw) = C (jw I - A)^-1 B + D.
// Discrete:   G(e^{jw Ts}) = C (e^{jw Ts} I - A)^-1 B + D.
// The evaluator reduces A once, so that each frequency is cheap. A is first
// split into its decoupled blocks (state_blocks.hpp: no entry of A couples
// two of them), G = D + sum over blocks of C_k (sI - A_k)^-1 B_k, and each
// block is reduced on its own:
// - to real modal form A = V M V^-1 (M block diagonal with 1 x 1 and 2 x 2
//   blocks, one per real eigenvalue and per complex pair), when V is well
//   conditioned: G = D + sum over blocks of their residues over (s - pole),
//   O(n p m) per frequency with no solve. A frequency where these terms
//   cancel (|G| far below the sum of their sizes, so their rounding would
//   show) is taken by the Hessenberg path instead;
// - to upper Hessenberg form H = Q^T A Q otherwise (a defective or nearly
//   defective A): one O(n^2) Hessenberg solve per frequency instead of a
//   dense O(n^3) LU.
// Both are as accurate as the dense LU to a small multiple of its rounding.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "aerotune/lti/state_space.hpp"

namespace aerotune {

namespace lti_detail {
// One term of a modal form (see src/lti/modal_residues.hpp).
struct ModalTerm {
  double re = 0.0, im = 0.0;  // the pole re + j im; a pair's other pole is re - j im
  bool pair = false;
  int first = 0;                    // its residues' column; a pair's N2 in first + 1
  double size1 = 0.0, size2 = 0.0;  // largest |entry| of each residue
};
}  // namespace lti_detail

enum class FrequencyUnit { kHz, kRadPerSec };

// Thread safety: at_point/at_rad_s write per-call scratch held in the
// evaluator (so that a call allocates nothing), hence use one evaluator per
// thread; copies are independent and cheap to make.
class FrequencyResponseEvaluator {
 public:
  enum class Method {
    kAuto,        // modal form where it is accurate, Hessenberg elsewhere
    kHessenberg,  // always the Hessenberg solve (reference for the modal path)
  };
  explicit FrequencyResponseEvaluator(const StateSpace& sys, Method method = Method::kAuto);

  // G at the complex point `s` (continuous) or `z` (discrete) directly.
  // Writes into `out` (resized once to outputs x inputs); no allocation when
  // `out` already has that size. If the point is exactly an eigenvalue of A
  // (a zero pivot) the response is unbounded and every entry is set to +inf.
  void at_point(std::complex<double> s_or_z, Eigen::MatrixXcd& out) const;

  // G at the real frequency w (rad/s): s = jw, or z = exp(jw Ts).
  void at_rad_s(double w, Eigen::MatrixXcd& out) const;
  Eigen::MatrixXcd at_rad_s(double w) const;

  // G on a list of frequencies in the given unit.
  std::vector<Eigen::MatrixXcd> evaluate(const std::vector<double>& frequencies,
                                         FrequencyUnit unit = FrequencyUnit::kRadPerSec) const;

  int num_inputs() const { return static_cast<int>(d_.cols()); }
  int num_outputs() const { return static_cast<int>(d_.rows()); }
  double sample_time() const { return ts_; }
  // Whether every block is in modal form (kAuto and each V well conditioned).
  bool uses_modal_form() const { return !blocks_.empty() && modal_blocks_ == blocks_.size(); }
  // The decoupled blocks A splits into, and how many are in modal form.
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  int num_modal_blocks() const { return static_cast<int>(modal_blocks_); }

  // Largest condition number cond_2(V) of the (column-normalised) modal
  // basis that the modal form accepts: its residues carry errors up to
  // ~cond(V) eps relative.
  static constexpr double kMaxModalCondition = 1e5;
  // Largest ratio (sum of the modal terms' magnitudes) / |G| at a point the
  // modal sum accepts: the sum's rounding is ~eps times the terms' sizes.
  static constexpr double kMaxModalCancellation = 1e3;

 private:
  // One decoupled block: its Hessenberg form H = Q^T A_k Q with Q^T B_k and
  // C_k Q (kept for the modal blocks too, for points where their sum
  // cancels), and whether its modes are in modes_.
  struct Block {
    Eigen::MatrixXd h, qt_b, c_q;
    bool modal = false;
  };
  // out += the block's C_k (sI - H)^-1 Q^T B_k; false when s is an
  // eigenvalue of the block (out is then +inf).
  bool add_hessenberg(const Block& block, std::complex<double> s, Eigen::MatrixXcd& out) const;
  // out = D + the modal blocks' modes at s; the sum of the terms' sizes in
  // `terms`. false when s is a pole (out is then +inf).
  bool modal_sum(std::complex<double> s, Eigen::MatrixXcd& out, double& terms) const;

  // Modal form: per mode, its residue (p x m, column-major) in column
  // `first` of residues_ and, for a pair, a second one in column first + 1:
  // a real pole l adds N / (s - l); a pair u +- j v adds
  // ((s - u) N1 + N2) / ((s - u)^2 + v^2).
  std::vector<lti_detail::ModalTerm> modes_;
  Eigen::MatrixXd residues_;
  std::vector<Block> blocks_;
  std::size_t modal_blocks_ = 0;
  Eigen::MatrixXd d_;
  double ts_ = 0.0;
  // Per-call scratch, sized once in the constructor for the largest block
  // (not thread-safe: one evaluator per thread). work_m_ holds (sI - H)
  // transposed and its LU factors; work_x_ the right-hand sides Q^T B, then
  // the solution.
  mutable Eigen::MatrixXcd work_m_;
  mutable Eigen::MatrixXcd work_x_;
};

// Reference path: a dense LU of (sI - A) at every frequency. For tests.
Eigen::MatrixXcd frequency_response_dense(const StateSpace& sys, double w_rad_s);

// n points from f0 to f1 (inclusive), log-spaced; f0, f1 > 0, n >= 1.
std::vector<double> logspace(double f0, double f1, int n);

}  // namespace aerotune
