#include "aerotune/lti/analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/discretize.hpp"
#include "lti/test_systems.hpp"

namespace aerotune {
namespace {

using testing::random_orthogonal;
using testing::random_stable_system;
using Eigen::MatrixXd;
constexpr double kInf = std::numeric_limits<double>::infinity();

StateSpace second_order(double wn, double zeta) {
  MatrixXd a(2, 2), b(2, 1), c(1, 2);
  a << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
  b << 0.0, wn * wn;
  c << 1.0, 0.0;
  return StateSpace(a, b, c, MatrixXd::Zero(1, 1));
}

StateSpace from_a(const MatrixXd& a, double ts = 0.0) {
  const int n = static_cast<int>(a.rows());
  return StateSpace(a, MatrixXd::Ones(n, 1), MatrixXd::Ones(1, n), MatrixXd::Zero(1, 1), ts);
}

TEST(Poles, ContinuousSecondOrderNaturalFrequencyAndDamping) {
  const double wn = 4.0;
  const double zeta = 0.3;
  const auto p = poles(second_order(wn, zeta));
  ASSERT_EQ(p.size(), 2u);
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  EXPECT_NEAR(p[0].value.real(), -zeta * wn, 1e-14);
  EXPECT_NEAR(p[0].value.imag(), -wd, 1e-14);  // negative imaginary part first
  EXPECT_NEAR(p[1].value.imag(), wd, 1e-14);
  for (const Pole& pole : p) {
    EXPECT_NEAR(pole.wn_rad_s, wn, 1e-14);
    EXPECT_NEAR(pole.zeta, zeta, 1e-14);
  }
}

TEST(Poles, DiscreteSecondOrderRecoversContinuousWnAndZeta) {
  const double wn = 4.0;
  const double zeta = 0.3;
  const double ts = 0.05;
  const auto p = poles(discretize(second_order(wn, zeta), ts));
  ASSERT_EQ(p.size(), 2u);
  // z = exp(s Ts) with s = -zeta wn -+ j wn sqrt(1 - zeta^2).
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  const std::complex<double> z = std::exp(std::complex<double>(-zeta * wn, -wd) * ts);
  EXPECT_NEAR(std::abs(p[0].value - z), 0.0, 1e-14);
  EXPECT_NEAR(std::abs(p[1].value - std::conj(z)), 0.0, 1e-14);
  for (const Pole& pole : p) {
    EXPECT_NEAR(pole.wn_rad_s, wn, 1e-12);
    EXPECT_NEAR(pole.zeta, zeta, 1e-12);
  }
}

TEST(Poles, RealOriginAndDelayPoles) {
  MatrixXd a = MatrixXd::Zero(3, 3);
  a.diagonal() << -2.0, 0.0, 3.0;
  const auto p = poles(from_a(a));
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].wn_rad_s, 0.0);  // the origin: wn = 0, zeta = 0
  EXPECT_EQ(p[0].zeta, 0.0);
  EXPECT_EQ(p[1].wn_rad_s, 2.0);
  EXPECT_EQ(p[1].zeta, 1.0);
  EXPECT_EQ(p[2].wn_rad_s, 3.0);
  EXPECT_EQ(p[2].zeta, -1.0);
  // Discrete: z = 0 (pure delay) is infinitely fast, z = 1 is the origin.
  MatrixXd ad = MatrixXd::Zero(3, 3);
  ad.diagonal() << 0.0, 1.0, 0.5;
  const auto pd = poles(from_a(ad, 0.1));
  ASSERT_EQ(pd.size(), 3u);
  EXPECT_EQ(pd[0].value, std::complex<double>(1.0, 0.0));
  EXPECT_EQ(pd[0].wn_rad_s, 0.0);
  EXPECT_NEAR(pd[1].wn_rad_s, std::log(2.0) / 0.1, 1e-13);
  EXPECT_EQ(pd[1].zeta, 1.0);
  EXPECT_EQ(pd[2].wn_rad_s, kInf);
  EXPECT_EQ(pd[2].zeta, 1.0);
}

TEST(Poles, SortedByNaturalFrequencyThenImaginaryPart) {
  // Poles -10, -1, -3 +- 4j (wn 5), mixed by a similarity transform.
  MatrixXd t = MatrixXd::Zero(4, 4);
  t(0, 0) = -10.0;
  t(1, 1) = -3.0;
  t(1, 2) = 4.0;
  t(2, 1) = -4.0;
  t(2, 2) = -3.0;
  t(3, 3) = -1.0;
  std::mt19937 rng(5);
  const MatrixXd q = random_orthogonal(4, rng);
  const auto p = poles(from_a(q * t * q.transpose()));
  ASSERT_EQ(p.size(), 4u);
  EXPECT_NEAR(p[0].value.real(), -1.0, 1e-13);
  EXPECT_NEAR(p[1].value.imag(), -4.0, 1e-13);
  EXPECT_NEAR(p[2].value.imag(), 4.0, 1e-13);
  EXPECT_NEAR(p[1].wn_rad_s, 5.0, 1e-13);
  EXPECT_NEAR(p[1].zeta, 0.6, 1e-13);
  EXPECT_NEAR(p[3].value.real(), -10.0, 1e-13);
}

TEST(Stability, AbscissaRadiusAndDecayMargin) {
  MatrixXd a = MatrixXd::Zero(2, 2);
  a.diagonal() << -0.5, -2.0;
  const StateSpace sys = from_a(a);
  EXPECT_NEAR(spectral_abscissa(sys), -0.5, 1e-15);
  EXPECT_NEAR(spectral_radius(sys), 2.0, 1e-15);
  EXPECT_TRUE(is_stable(sys));
  EXPECT_TRUE(is_stable(sys, 0.4));
  EXPECT_FALSE(is_stable(sys, 0.6));
  a(0, 0) = 0.01;
  EXPECT_FALSE(is_stable(from_a(a)));
  a(0, 0) = 0.0;
  EXPECT_FALSE(is_stable(from_a(a)));  // marginal is not asymptotically stable
  // Discrete: z = 0.9 at Ts = 0.1 decays at -ln(0.9)/0.1 = 1.0536 1/s.
  MatrixXd ad = MatrixXd::Zero(2, 2);
  ad.diagonal() << 0.9, -0.3;
  const StateSpace d = from_a(ad, 0.1);
  EXPECT_NEAR(spectral_abscissa(d), std::log(0.9) / 0.1, 1e-14);
  EXPECT_NEAR(spectral_radius(d), 0.9, 1e-15);
  EXPECT_TRUE(is_stable(d, 1.05));
  EXPECT_FALSE(is_stable(d, 1.06));
  ad(1, 1) = -1.01;
  EXPECT_FALSE(is_stable(from_a(ad, 0.1)));
  // ZOH keeps the decay rate: z = exp(s Ts).
  const StateSpace c = random_stable_system(8, 1, 1, 3);
  EXPECT_NEAR(spectral_abscissa(discretize(c, 0.01)), spectral_abscissa(c), 1e-10);
  // No states: nothing to be unstable.
  EXPECT_EQ(spectral_abscissa(StateSpace::gain(MatrixXd::Ones(1, 1))), -kInf);
  EXPECT_TRUE(is_stable(StateSpace::gain(MatrixXd::Ones(1, 1))));
  EXPECT_THROW(is_stable(sys, -1.0), InputError);
}

TEST(DcGain, ClosedFormContinuousAndDiscrete) {
  // A = diag(-1, -2), B = I: G(0) = C diag(1, 1/2) + D.
  MatrixXd a = MatrixXd::Zero(2, 2);
  a.diagonal() << -1.0, -2.0;
  MatrixXd c(2, 2), d(2, 2), expected(2, 2);
  c << 1, 1, 0, 3;
  d << 0.5, 0, 0, 0;
  expected << 1.5, 0.5, 0, 1.5;
  const StateSpace sys(a, MatrixXd::Identity(2, 2), c, d);
  EXPECT_LT((dc_gain(sys) - expected).norm(), 1e-15);
  // ZOH and Tustin keep the steady-state gain.
  EXPECT_LT((dc_gain(discretize(sys, 0.01)) - expected).norm(), 1e-13);
  DiscretizationOptions tustin;
  tustin.method = DiscretizationMethod::kTustin;
  EXPECT_LT((dc_gain(discretize(sys, 0.2, tustin)) - expected).norm(), 1e-13);
}

// x1' = -x1 + u1, x2' = u2 (integrator), x3' = 0 (uncontrollable integrator),
// x4' = u1 (unobservable integrator); y1 = x1 + x3, y2 = x2, y3 = x1 + x2.
StateSpace integrator_system() {
  MatrixXd a = MatrixXd::Zero(4, 4);
  a(0, 0) = -1.0;
  MatrixXd b = MatrixXd::Zero(4, 2);
  b(0, 0) = 1.0;
  b(1, 1) = 1.0;
  b(3, 0) = 1.0;
  MatrixXd c = MatrixXd::Zero(3, 4);
  c(0, 0) = 1.0;
  c(0, 2) = 1.0;
  c(1, 1) = 1.0;
  c(2, 0) = 1.0;
  c(2, 1) = 1.0;
  MatrixXd d = MatrixXd::Zero(3, 2);
  d(2, 1) = 0.25;
  return StateSpace(a, b, c, d);
}

void expect_integrator_dc_gain(const MatrixXd& g) {
  ASSERT_EQ(g.rows(), 3);
  ASSERT_EQ(g.cols(), 2);
  EXPECT_NEAR(g(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(g(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(g(1, 0), 0.0, 1e-12);
  EXPECT_EQ(g(1, 1), kInf);
  EXPECT_NEAR(g(2, 0), 1.0, 1e-12);
  EXPECT_EQ(g(2, 1), kInf);
}

TEST(DcGain, UnboundedOnlyWhereAnIntegratorReachesTheChannel) {
  const StateSpace sys = integrator_system();
  expect_integrator_dc_gain(dc_gain(sys));
  // Independent of the coordinates: a random orthogonal change of state.
  std::mt19937 rng(17);
  const MatrixXd q = random_orthogonal(4, rng);
  const StateSpace rotated(q.transpose() * sys.a() * q, q.transpose() * sys.b(), sys.c() * q,
                           sys.d());
  expect_integrator_dc_gain(dc_gain(rotated));
  // Discrete (z = 1 after ZOH).
  expect_integrator_dc_gain(dc_gain(discretize(sys, 0.01)));
  expect_integrator_dc_gain(dc_gain(discretize(rotated, 0.02)));
}

// Like the R-50 hover model: a non-normal "lateral" block (|A| >> |poles|)
// drives, but is not driven by, a "yaw" block that ends in a heading
// integrator. Rounding in the Krylov bases leaves residuals far above eps
// where the structure says zero; the heading must not leak into the
// lateral channels.
TEST(DcGain, NonNormalPlantWithAHeadingIntegrator) {
  const int nl = 9, ny = 3;
  const int n = nl + ny + 1;
  std::mt19937 rng(50);
  const StateSpace lateral = random_stable_system(nl, 2, 1, 7, 0.3, 20.0);
  // Diagonal similarity: same poles, much larger entries.
  Eigen::VectorXd scale(nl);
  for (int i = 0; i < nl; ++i) scale(i) = std::pow(3.0, i - nl / 2);
  const MatrixXd l = scale.asDiagonal() * lateral.a() * scale.cwiseInverse().asDiagonal();
  MatrixXd a = MatrixXd::Zero(n, n);
  a.topLeftCorner(nl, nl) = l;
  a.block(nl, 0, ny, nl) = testing::random_matrix(ny, nl, rng) * 5.0;  // lateral -> yaw
  a.block(nl, nl, ny, ny) = random_stable_system(ny, 1, 1, 8, 2.0, 10.0).a();
  a(n - 1, nl) = 1.0;  // psi' = r (the first yaw state)
  MatrixXd b = MatrixXd::Zero(n, 3);
  b.topLeftCorner(nl, 2) = scale.asDiagonal() * lateral.b();
  b.block(nl, 2, ny, 1) = testing::random_matrix(ny, 1, rng);
  MatrixXd c = MatrixXd::Zero(3, n);
  c(0, 0) = 1.0;       // a lateral state
  c(1, n - 1) = 1.0;   // psi
  c(2, nl) = 1.0;      // yaw rate
  const StateSpace sys(a, b, c, MatrixXd::Zero(3, 3));
  ASSERT_GT(a.norm(), 30.0 * spectral_radius(sys));  // strongly non-normal
  // Reference: psi feeds nothing, so without it the other outputs are the
  // same and A is invertible (a direct solve, not the per-channel path).
  const StateSpace without_psi(a.topLeftCorner(n - 1, n - 1), b.topRows(n - 1),
                               c.topLeftCorner(3, n - 1), MatrixXd::Zero(3, 3));
  const MatrixXd expected = dc_gain(without_psi);
  for (const StateSpace& s : {sys, discretize(sys, 0.01)}) {
    const MatrixXd g = dc_gain(s);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(g(0, j), expected(0, j), 1e-8 * (1 + std::abs(expected(0, j)))) << j;
      EXPECT_NEAR(g(2, j), expected(2, j), 1e-8 * (1 + std::abs(expected(2, j)))) << j;
      EXPECT_EQ(g(1, j), kInf) << j;  // every input reaches the heading
    }
  }
}

TEST(DcGain, DoubleIntegratorAndStaticGain) {
  MatrixXd a(2, 2);
  a << 0, 1, 0, 0;
  MatrixXd b(2, 1);
  b << 0, 1;
  MatrixXd c(2, 2);
  c << 1, 0, 0, 1;
  const MatrixXd g = dc_gain(StateSpace(a, b, c, MatrixXd::Zero(2, 1)));
  EXPECT_EQ(g(0, 0), kInf);
  EXPECT_EQ(g(1, 0), kInf);
  MatrixXd k(1, 2);
  k << 2.0, -3.0;
  EXPECT_EQ(dc_gain(StateSpace::gain(k)), k);
}

}  // namespace
}  // namespace aerotune
