// Frequency response of a state-space system.
//
// Continuous: G(jw) = C (jw I - A)^-1 B + D.
// Discrete:   G(e^{jw Ts}) = C (e^{jw Ts} I - A)^-1 B + D.
// The evaluator reduces A once, so that each frequency is cheap:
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

  int num_inputs() const { return static_cast<int>(qt_b_.cols()); }
  int num_outputs() const { return static_cast<int>(c_q_.rows()); }
  double sample_time() const { return ts_; }
  // Whether the modal form is in use (kAuto and V well conditioned).
  bool uses_modal_form() const { return modal_; }

  // Largest condition number cond_2(V) of the (column-normalised) modal
  // basis that the modal form accepts: its residues carry errors up to
  // ~cond(V) eps relative.
  static constexpr double kMaxModalCondition = 1e5;
  // Largest ratio (sum of the modal terms' magnitudes) / |G| at a point the
  // modal sum accepts: the sum's rounding is ~eps times the terms' sizes.
  static constexpr double kMaxModalCancellation = 1e3;

 private:
  struct Mode {
    double re = 0.0, im = 0.0;  // the pole re + j im; a pair's other pole is re - j im
    bool pair = false;
    int first = 0;                    // its residues' column in residues_
    double size1 = 0.0, size2 = 0.0;  // largest |entry| of each residue
  };
  void build_modal_form(const StateSpace& sys);
  void at_point_hessenberg(std::complex<double> s, Eigen::MatrixXcd& out) const;
  // false when the point's modal terms cancel too much (out is then scratch).
  bool at_point_modal(std::complex<double> s, Eigen::MatrixXcd& out) const;

  // Modal form: per mode, its residue (p x m, column-major) in column
  // `first` of residues_ and, for a pair, a second one in column first + 1:
  // a real pole l adds N / (s - l); a pair u +- j v adds
  // ((s - u) N1 + N2) / ((s - u)^2 + v^2).
  std::vector<Mode> modes_;
  Eigen::MatrixXd residues_;
  bool modal_ = false;
  Eigen::MatrixXd h_;       // upper Hessenberg form of A
  Eigen::MatrixXd qt_b_;    // Q^T B
  Eigen::MatrixXd c_q_;     // C Q
  Eigen::MatrixXd d_;
  double ts_ = 0.0;
  // Per-call scratch, sized once in the constructor (not thread-safe: one
  // evaluator per thread). work_m_ holds (sI - H) transposed and its LU
  // factors; work_x_ the right-hand sides Q^T B, then the solution.
  mutable Eigen::MatrixXcd work_m_;
  mutable Eigen::MatrixXcd work_x_;
};

// Reference path: a dense LU of (sI - A) at every frequency. For tests.
Eigen::MatrixXcd frequency_response_dense(const StateSpace& sys, double w_rad_s);

// n points from f0 to f1 (inclusive), log-spaced; f0, f1 > 0, n >= 1.
std::vector<double> logspace(double f0, double f1, int n);

}  // namespace aerotune
