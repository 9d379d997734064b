// The FIR forms of the frequency-sampling filters against their transfer-
// function definitions (reference sec. 2) and the step weights Q(m) (sec. 4).
#include "aerotune/core/constants.hpp"
#include "aerotune/ident/fsf_regressors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

using cd = std::complex<double>;

// sum_k h(k) z^-k
cd fir_at(const Eigen::VectorXd& h, cd z) {
  cd acc = 0.0;
  for (Eigen::Index k = h.size() - 1; k >= 0; --k) acc = acc / z + h(k);  // Horner in z^-1
  return acc;
}

// The closed forms of F_0, F_R,l, F_I,l from the reference.
cd f0(int n_settle, cd z) {
  const cd zi = 1.0 / z;
  return (1.0 - std::pow(zi, n_settle)) / (static_cast<double>(n_settle) * (1.0 - zi));
}
cd fr(int n_settle, int l, cd z) {
  const double w = 2.0 * kPi * l / n_settle;
  const cd zi = 1.0 / z;
  return (1.0 - std::pow(zi, n_settle)) * (2.0 - 2.0 * std::cos(w) * zi) /
         (static_cast<double>(n_settle) * (1.0 - 2.0 * std::cos(w) * zi + zi * zi));
}
cd fi(int n_settle, int l, cd z) {
  const double w = 2.0 * kPi * l / n_settle;
  const cd zi = 1.0 / z;
  return (1.0 - std::pow(zi, n_settle)) * (-2.0 * std::sin(w) * zi) /
         (static_cast<double>(n_settle) * (1.0 - 2.0 * std::cos(w) * zi + zi * zi));
}

TEST(FsfRegressors, ImpulseResponsesMatchTransferFunctions) {
  const int n_settle = 50, n = 11;
  const Eigen::MatrixXd h = fsf_impulse_responses(n_settle, n);
  ASSERT_EQ(h.rows(), n_settle);
  ASSERT_EQ(h.cols(), n);
  // Points off the unit circle and on it between the sampling frequencies.
  for (cd z : {std::polar(1.1, 0.3), std::polar(0.9, 1.7), std::polar(1.0, 0.05),
               std::polar(1.0, 2.0 * kPi * 3.5 / n_settle), std::polar(1.3, -2.2)}) {
    EXPECT_NEAR(std::abs(fir_at(h.col(0), z) - f0(n_settle, z)), 0.0, 1e-12);
    for (int l = 1; l <= (n - 1) / 2; ++l) {
      EXPECT_NEAR(std::abs(fir_at(h.col(2 * l - 1), z) - fr(n_settle, l, z)), 0.0, 1e-12)
          << "F_R," << l << " at z = " << z;
      EXPECT_NEAR(std::abs(fir_at(h.col(2 * l), z) - fi(n_settle, l, z)), 0.0, 1e-12)
          << "F_I," << l << " at z = " << z;
    }
  }
}

TEST(FsfRegressors, SamplingFiltersReproduceAnyFirOfLengthN) {
  // With n = N (odd) the model is complete: sum_l G(e^{j w_l}) H_l(z) = G(z).
  const int n_settle = 31;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::VectorXd g(n_settle);
  for (int k = 0; k < n_settle; ++k) g(k) = uni(rng);
  auto g_at = [&](cd z) { return fir_at(g, z); };
  const int half = (n_settle - 1) / 2;
  for (cd z : {std::polar(1.2, 0.4), std::polar(0.8, -1.1), std::polar(1.0, 0.123)}) {
    cd sum = 0.0;
    for (int l = -half; l <= half; ++l) {
      const double w = 2.0 * kPi * l / n_settle;
      const cd hl = (1.0 - std::pow(1.0 / z, n_settle)) /
                    (static_cast<double>(n_settle) * (1.0 - std::polar(1.0, w) / z));
      sum += g_at(std::polar(1.0, w)) * hl;
    }
    // (1 - z^-N) grows like |z|^-N inside the unit circle: relative tolerance.
    const double scale = std::max(1.0, std::pow(std::abs(z), -n_settle));
    EXPECT_NEAR(std::abs(sum - g_at(z)), 0.0, 1e-13 * scale) << "z = " << z;
  }
  // The same in real form: theta = [G(0), R_1, I_1, ...] through the FIR columns.
  Eigen::VectorXd theta(n_settle);
  theta(0) = g.sum();
  for (int l = 1; l <= half; ++l) {
    const cd gl = g_at(std::polar(1.0, 2.0 * kPi * l / n_settle));
    theta(2 * l - 1) = gl.real();
    theta(2 * l) = gl.imag();
  }
  const Eigen::MatrixXd h = fsf_impulse_responses(n_settle, n_settle);
  EXPECT_LT((h * theta - g).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(FsfRegressors, RegressorsEqualDirectConvolution) {
  const int n_settle = 40, n = 9, m = 300;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::VectorXd u(m);
  for (int k = 0; k < m; ++k) u(k) = uni(rng);
  const Eigen::MatrixXd h = fsf_impulse_responses(n_settle, n);
  const Eigen::MatrixXd phi = fsf_regressors(u, n_settle, n);
  ASSERT_EQ(phi.rows(), m);
  ASSERT_EQ(phi.cols(), n);
  double worst = 0.0;
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < n; ++j) {
      double acc = 0.0;
      for (int i = 0; i < n_settle && i <= k; ++i) acc += h(i, j) * u(k - i);
      worst = std::max(worst, std::abs(acc - phi(k, j)));
    }
  }
  EXPECT_LT(worst, 1e-13);
}

TEST(FsfRegressors, NoDriftOnLongRecords) {
  // A constant input: after N samples F_0 gives exactly 1 and every other
  // filter exactly 0 (a full period of cos/sin), at any distance from the
  // start. The recursive forms, with poles on the unit circle, would drift.
  const int n_settle = 500, n = 21, m = 5000;
  const Eigen::MatrixXd phi = fsf_regressors(Eigen::VectorXd::Ones(m), n_settle, n);
  const Eigen::MatrixXd tail = phi.bottomRows(m - n_settle);
  EXPECT_LT((tail.col(0).array() - 1.0).abs().maxCoeff(), 1e-12);
  EXPECT_LT(tail.rightCols(n - 1).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FsfRegressors, StepWeightsAreCumulativeImpulseResponses) {
  const int n_settle = 60, n = 15, samples = 2 * n_settle;
  const Eigen::MatrixXd h = fsf_impulse_responses(n_settle, n);
  const Eigen::MatrixXd q = fsf_step_weights(n_settle, n, samples);
  Eigen::RowVectorXd cum = Eigen::RowVectorXd::Zero(n);
  double worst = 0.0;
  for (int m = 0; m < samples; ++m) {
    if (m < n_settle) cum += h.row(m);
    worst = std::max(worst, (q.row(m) - cum).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
  // From m = N-1 on, g_m = G(0).
  EXPECT_LT((q.row(n_settle - 1) - Eigen::RowVectorXd::Unit(n, 0)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FsfRegressors, FrequenciesAreMultiplesOfTheFundamental) {
  const Eigen::VectorXd w = fsf_frequencies(500, 21);
  ASSERT_EQ(w.size(), 11);
  EXPECT_DOUBLE_EQ(w(0), 0.0);
  EXPECT_NEAR(w(10), 2.0 * kPi * 10 / 500, 1e-15);
}

TEST(FsfRegressors, RejectsBadSizes) {
  try {
    fsf_impulse_responses(100, 20);
    FAIL() << "even n accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("odd"), std::string::npos) << e.what();
  }
  try {
    fsf_impulse_responses(9, 11);
    FAIL() << "n > N accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("must not exceed"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fsf_step_weights(0, 1, 3), InputError);
}

}  // namespace
}  // namespace aerotune
