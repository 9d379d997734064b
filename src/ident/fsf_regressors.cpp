#include "aerotune/core/constants.hpp"
#include "aerotune/ident/fsf_regressors.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

void check_sizes(int n_settle, int n_freq) {
  if (n_settle < 1) {
    throw InputError(fmt::format("settling samples N = {}: must be at least 1", n_settle));
  }
  if (n_freq < 1 || n_freq % 2 == 0) {
    throw InputError(
        fmt::format("number of frequencies n = {}: must be odd and at least 1", n_freq));
  }
  if (n_freq > n_settle) {
    throw InputError(fmt::format(
        "number of frequencies n = {}: must not exceed the settling samples N = {}", n_freq,
        n_settle));
  }
}


}  // namespace

Eigen::VectorXd fsf_frequencies(int settling_samples, int num_frequencies) {
  check_sizes(settling_samples, num_frequencies);
  const int m = (num_frequencies - 1) / 2;
  Eigen::VectorXd w(m + 1);
  for (int l = 0; l <= m; ++l) w(l) = 2.0 * kPi * l / settling_samples;
  return w;
}

Eigen::MatrixXd fsf_impulse_responses(int settling_samples, int num_frequencies) {
  check_sizes(settling_samples, num_frequencies);
  const int n_settle = settling_samples;
  const int m = (num_frequencies - 1) / 2;
  const double inv_n = 1.0 / n_settle;
  Eigen::MatrixXd h(n_settle, num_frequencies);
  for (int k = 0; k < n_settle; ++k) {
    h(k, 0) = inv_n;
    for (int l = 1; l <= m; ++l) {
      // Reduce l k modulo N before scaling so the angle stays in [0, 2 pi):
      // cos/sin of a small exact argument, no growth of rounding with k.
      const long long r = (static_cast<long long>(l) * k) % n_settle;
      const double angle = 2.0 * kPi * static_cast<double>(r) / n_settle;
      h(k, 2 * l - 1) = 2.0 * inv_n * std::cos(angle);
      h(k, 2 * l) = -2.0 * inv_n * std::sin(angle);
    }
  }
  return h;
}

Eigen::MatrixXd fsf_regressors(const Eigen::VectorXd& u, int settling_samples,
                               int num_frequencies) {
  const Eigen::MatrixXd h = fsf_impulse_responses(settling_samples, num_frequencies);
  const Eigen::Index rows = u.size();
  const Eigen::Index n_settle = settling_samples;
  Eigen::MatrixXd phi(rows, num_frequencies);
  if (rows == 0) return phi;
  // u_pad = [0 (N-1 times), u]; row k of the Hankel matrix H is
  // u_pad[k .. k+N-1], so (H h_rev)(k, j) = sum_i h(i, j) u(k - i).
  Eigen::VectorXd u_pad = Eigen::VectorXd::Zero(rows + n_settle - 1);
  u_pad.tail(rows) = u;
  const Eigen::MatrixXd h_rev = h.colwise().reverse();
  using HankelMap =
      Eigen::Map<const Eigen::MatrixXd, Eigen::Unaligned, Eigen::Stride<Eigen::Dynamic, 1>>;
  const HankelMap hankel(u_pad.data(), rows, n_settle, Eigen::Stride<Eigen::Dynamic, 1>(1, 1));
  phi.noalias() = hankel * h_rev;
  return phi;
}

Eigen::MatrixXd fsf_step_weights(int settling_samples, int num_frequencies, int samples) {
  check_sizes(settling_samples, num_frequencies);
  if (samples < 0) throw InputError(fmt::format("step samples = {}: must be >= 0", samples));
  const int n_settle = settling_samples;
  const int m_max = (num_frequencies - 1) / 2;
  const double inv_n = 1.0 / n_settle;
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(samples, num_frequencies);
  for (int m = 0; m < samples; ++m) {
    if (m >= n_settle - 1) {
      q(m, 0) = 1.0;  // the FIR has settled: g_m = G(0)
      continue;
    }
    q(m, 0) = (m + 1) * inv_n;
    for (int l = 1; l <= m_max; ++l) {
      const double w = 2.0 * kPi * l / n_settle;
      const double s = std::sin((m + 1) * w / 2.0) / std::sin(w / 2.0);
      q(m, 2 * l - 1) = 2.0 * inv_n * s * std::cos(m * w / 2.0);
      q(m, 2 * l) = -2.0 * inv_n * s * std::sin(m * w / 2.0);
    }
  }
  return q;
}

}  // namespace aerotune
