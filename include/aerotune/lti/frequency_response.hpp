// Frequency response of a state-space system.
//
// Continuous: G(jw) = C (jw I - A)^-1 B + D.
// Discrete:   G(e^{jw Ts}) = C (e^{jw Ts} I - A)^-1 B + D.
// The evaluator reduces A to upper Hessenberg form H = Q^T A Q once, so each
// frequency costs one O(n^2) Hessenberg solve instead of a dense O(n^3) LU.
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
  explicit FrequencyResponseEvaluator(const StateSpace& sys);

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

 private:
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
