// Frequency-sampling-filter (FSF) model of a stable system that settles in N
// samples (docs/reference/fsf-step-identification.md, sec. 2).
//
//   G(z) = G(0) F_0(z) + sum_{l=1}^{m} [ R_l F_R,l(z) + I_l F_I,l(z) ],  m = (n-1)/2,
//   w_l = 2 pi l / N,  G(e^{j w_l}) = R_l + j I_l.
//
// The parameter vector is theta = [G(0), R_1, I_1, ..., R_m, I_m] (size n).
// The filters' recursive forms have poles on the unit circle and drift in
// floating point, so they are applied here as their exact length-N impulse
// responses:  F_0: 1/N,  F_R,l: (2/N) cos(w_l k),  F_I,l: -(2/N) sin(w_l k),
// k = 0..N-1.
#pragma once

#include <Eigen/Dense>

namespace aerotune {

// Frequencies w_l = 2 pi l / N (rad/sample), l = 0..(n-1)/2.
// Requires N >= 1 and n odd with 1 <= n <= N (InputError otherwise).
Eigen::VectorXd fsf_frequencies(int settling_samples, int num_frequencies);

// N x n matrix whose column j is the impulse response of the j-th filter in
// theta order (F_0, F_R,1, F_I,1, ...), samples k = 0..N-1.
Eigen::MatrixXd fsf_impulse_responses(int settling_samples, int num_frequencies);

// M x n regressor matrix Phi(k, j) = sum_{i=0}^{N-1} h_j(i) u(k - i) for the
// input record u (size M), taking u(k) = 0 for k < 0 (experiment from rest).
// Computed as one product of the Hankel view of the zero-padded input with
// the time-reversed impulse responses (no recursion, no per-row allocation).
Eigen::MatrixXd fsf_regressors(const Eigen::VectorXd& u, int settling_samples,
                               int num_frequencies);

// Step-response weights: row m (m = 0..samples-1) is Q(m)^T, so that the
// step response of the FSF model is g_m = Q(m)^T theta (sec. 4):
//   Q_0(m) = (m+1)/N,  Q_R,l(m) = (2/N) S_l(m) cos(m w_l/2),
//   Q_I,l(m) = -(2/N) S_l(m) sin(m w_l/2),  S_l(m) = sin((m+1) w_l/2)/sin(w_l/2),
// and Q(m) = e_0 (g_m = G(0)) for m >= N-1.
Eigen::MatrixXd fsf_step_weights(int settling_samples, int num_frequencies, int samples);

}  // namespace aerotune
