#include "aerotune/core/constants.hpp"
#include "aerotune/lti/frequency_response.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/discretize.hpp"
#include "lti/test_systems.hpp"

namespace aerotune {
namespace {

using testing::random_stable_system;
using testing::random_system;
using testing::relative_error;
using Complex = std::complex<double>;

// wn^2 / (s^2 + 2 zeta wn s + wn^2) in companion form.
StateSpace second_order(double wn, double zeta) {
  Eigen::MatrixXd a(2, 2), b(2, 1), c(1, 2), d(1, 1);
  a << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
  b << 0.0, wn * wn;
  c << 1.0, 0.0;
  d << 0.0;
  return StateSpace(a, b, c, d);
}

TEST(FrequencyResponse, SecondOrderMagnitudeAndPhaseMatchFormula) {
  const double wn = 4.0;
  const double zeta = 0.15;
  const FrequencyResponseEvaluator evaluator(second_order(wn, zeta));
  for (double w : {0.01, 1.0, 2.0, 4.0, 7.5, 40.0, 1e3}) {
    const Complex g = evaluator.at_rad_s(w)(0, 0);
    const double re = wn * wn - w * w;
    const double im = 2.0 * zeta * wn * w;
    const double magnitude = wn * wn / std::hypot(re, im);
    const double phase = -std::atan2(im, re);
    EXPECT_NEAR(std::abs(g), magnitude, 1e-12 * magnitude) << "w = " << w;
    EXPECT_NEAR(std::arg(g), phase, 1e-12) << "w = " << w;
  }
  // At w = wn: |G| = 1/(2 zeta), phase -90 deg exactly.
  const Complex at_wn = evaluator.at_rad_s(wn)(0, 0);
  EXPECT_NEAR(std::abs(at_wn), 1.0 / (2.0 * zeta), 1e-12);
  EXPECT_NEAR(std::arg(at_wn), -kPi / 2.0, 1e-12);
}

TEST(FrequencyResponse, DiscreteFirstOrderMatchesFormula) {
  // y[k+1] = a y[k] + (1 - a) u[k]: G(z) = (1 - a)/(z - a).
  const double a = 0.8;
  const double ts = 0.02;
  const StateSpace sys(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, 1 - a),
                       Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1), ts);
  const FrequencyResponseEvaluator evaluator(sys);
  for (double w : {0.0, 0.1, 10.0, 100.0, 0.999 * kPi / ts}) {
    const Complex z = std::exp(Complex(0.0, w * ts));
    const Complex expected = (1.0 - a) / (z - a);
    EXPECT_LT(std::abs(evaluator.at_rad_s(w)(0, 0) - expected), 1e-14) << "w = " << w;
  }
  EXPECT_EQ(evaluator.sample_time(), ts);
}

TEST(FrequencyResponse, HertzAndRadiansAgree) {
  const StateSpace sys = random_stable_system(6, 2, 3, 11);
  const FrequencyResponseEvaluator evaluator(sys);
  const std::vector<double> hz = {0.01, 0.5, 3.0};
  const auto by_hz = evaluator.evaluate(hz, FrequencyUnit::kHz);
  ASSERT_EQ(by_hz.size(), hz.size());
  for (std::size_t i = 0; i < hz.size(); ++i) {
    EXPECT_LT(relative_error(by_hz[i], evaluator.at_rad_s(2.0 * kPi * hz[i])), 1e-15);
  }
  const auto by_rad = evaluator.evaluate({2.0});
  EXPECT_LT(relative_error(by_rad[0], evaluator.at_rad_s(2.0)), 1e-15);
}

using Method = FrequencyResponseEvaluator::Method;

// Worst relative difference between the evaluator's path and the dense one,
// over both of the evaluator's methods (modal where accurate, Hessenberg).
double worst_hessenberg_vs_dense(const StateSpace& sys, const std::vector<double>& w) {
  double worst = 0.0;
  for (Method method : {Method::kAuto, Method::kHessenberg}) {
    const FrequencyResponseEvaluator evaluator(sys, method);
    Eigen::MatrixXcd out;
    for (double wi : w) {
      evaluator.at_rad_s(wi, out);
      worst = std::max(worst, relative_error(out, frequency_response_dense(sys, wi)));
    }
  }
  return worst;
}

TEST(FrequencyResponse, HessenbergMatchesDenseOnRandomSystems) {
  const std::vector<double> grid = logspace(1e-3, 1e3, 61);
  for (unsigned seed = 1; seed <= 6; ++seed) {
    for (int n : {1, 2, 3, 7, 14, 25}) {
      const StateSpace sys = random_system(n, 1 + seed % 3, 1 + (seed + n) % 4, seed * 100 + n);
      EXPECT_LT(worst_hessenberg_vs_dense(sys, grid), 1e-10) << "seed " << seed << " n " << n;
      // The same system sampled: a random A gives poles anywhere in the z-plane.
      const StateSpace discrete(sys.a() * 0.3, sys.b(), sys.c(), sys.d(), 0.01);
      EXPECT_LT(worst_hessenberg_vs_dense(discrete, logspace(0.01, 0.999 * kPi / 0.01, 61)), 1e-10)
          << "discrete seed " << seed << " n " << n;
    }
  }
}

TEST(FrequencyResponse, HessenbergMatchesDenseOnStiffSystems) {
  // Poles from 1e-2 to 1e4 rad/s, continuous and after ZOH at 10 ms. (The
  // two paths differ by up to ~cond(sI - A) eps; a wider spread is checked
  // against an extended-precision reference below.)
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const StateSpace sys = random_stable_system(12, 2, 3, seed, 1e-2, 1e4);
    EXPECT_LT(worst_hessenberg_vs_dense(sys, logspace(1e-5, 1e6, 111)), 1e-10) << "seed " << seed;
    const StateSpace discrete = discretize(sys, 0.01);
    EXPECT_LT(worst_hessenberg_vs_dense(discrete, logspace(1e-4, 0.999 * kPi / 0.01, 111)), 1e-10)
        << "discrete seed " << seed;
  }
}

// G in long double (x87 extended, eps ~ 1e-19): the truth for both paths.
Eigen::MatrixXcd extended_precision_response(const StateSpace& sys, double w) {
  using ComplexL = std::complex<long double>;
  using MatrixL = Eigen::Matrix<ComplexL, Eigen::Dynamic, Eigen::Dynamic>;
  const long double wl = w;
  const long double ts = sys.sample_time();
  const ComplexL s = sys.is_discrete() ? ComplexL(std::cos(wl * ts), std::sin(wl * ts))
                                       : ComplexL(0.0L, wl);
  const auto widen = [](const Eigen::MatrixXd& m) -> MatrixL {
    return m.cast<long double>().cast<ComplexL>();
  };
  MatrixL m = -widen(sys.a());
  m.diagonal().array() += s;
  const MatrixL g = widen(sys.c()) * m.fullPivLu().solve(widen(sys.b())) + widen(sys.d());
  Eigen::MatrixXcd result(g.rows(), g.cols());
  for (Eigen::Index j = 0; j < g.cols(); ++j) {
    for (Eigen::Index i = 0; i < g.rows(); ++i) {
      result(i, j) = Complex(static_cast<double>(g(i, j).real()), static_cast<double>(g(i, j).imag()));
    }
  }
  return result;
}

TEST(FrequencyResponse, HessenbergIsAsAccurateAsDenseOnVeryStiffSystems) {
  // Poles from 1e-3 to 1e4 rad/s (cond(A) ~ 1e6): both paths lose digits to
  // conditioning; the Hessenberg one must not lose more than the dense one.
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const StateSpace sys = random_stable_system(12, 2, 3, seed, 1e-3, 1e4);
    const FrequencyResponseEvaluator hessenberg_path(sys, Method::kHessenberg);
    const FrequencyResponseEvaluator automatic(sys);
    double hessenberg = 0.0;
    double modal = 0.0;
    double dense = 0.0;
    for (double w : logspace(1e-5, 1e6, 56)) {
      const Eigen::MatrixXcd truth = extended_precision_response(sys, w);
      hessenberg = std::max(hessenberg, relative_error(hessenberg_path.at_rad_s(w), truth));
      modal = std::max(modal, relative_error(automatic.at_rad_s(w), truth));
      dense = std::max(dense, relative_error(frequency_response_dense(sys, w), truth));
    }
    EXPECT_LT(hessenberg, 1e-9) << "seed " << seed;
    EXPECT_LT(hessenberg, 10.0 * dense + 1e-14) << "seed " << seed << " dense " << dense;
    EXPECT_LT(modal, 1e-9) << "seed " << seed;
    EXPECT_LT(modal, 10.0 * dense + 1e-14) << "seed " << seed << " dense " << dense;
  }
}

TEST(FrequencyResponse, HessenbergMatchesDenseOnR50SizedSystem) {
  // 14 states, 4 inputs, 7 outputs like the R-50 hover model, fixed seed.
  const StateSpace sys = random_stable_system(14, 4, 7, 50, 0.05, 25.0);
  const std::vector<double> hz = logspace(0.01, 0.999 * 50.0, 200);
  std::vector<double> w;
  for (double f : hz) w.push_back(2.0 * kPi * f);
  EXPECT_LT(worst_hessenberg_vs_dense(sys, w), 1e-10);
  const StateSpace discrete = discretize(sys, 0.01);
  EXPECT_LT(worst_hessenberg_vs_dense(discrete, w), 1e-10);
  const FrequencyResponseEvaluator evaluator(discrete);
  EXPECT_EQ(evaluator.num_inputs(), 4);
  EXPECT_EQ(evaluator.num_outputs(), 7);
}

TEST(FrequencyResponse, PivotingHandlesZeroAndTinyDiagonals) {
  // A cyclic shift is already Hessenberg with a zero diagonal: at s = 0 every
  // pivot of sI - H is zero without the row swaps, and tiny for s = 1e-9 j.
  const int n = 6;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) a(i, i - 1) = 1.0;
  a(0, n - 1) = 1.0;
  const StateSpace sys(a, Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(n, n),
                       Eigen::MatrixXd::Zero(n, n));
  const FrequencyResponseEvaluator evaluator(sys, Method::kHessenberg);
  // G(0) = (-A)^-1 = -A^T (A is a permutation).
  EXPECT_LT(relative_error(evaluator.at_rad_s(0.0), (-a.transpose()).cast<Complex>().eval()), 1e-15);
  for (double w : {1e-9, 1e-5, 0.5}) {
    EXPECT_LT(relative_error(evaluator.at_rad_s(w), frequency_response_dense(sys, w)), 1e-13)
        << "w = " << w;
  }
  // The modal form of the same (normal) A: to rounding.
  const FrequencyResponseEvaluator modal(sys);
  EXPECT_TRUE(modal.uses_modal_form());
  EXPECT_LT(relative_error(modal.at_rad_s(0.0), (-a.transpose()).cast<Complex>().eval()), 1e-14);
}

TEST(FrequencyResponse, DensePathIsNotTrivial) {
  // Guard for the comparisons above: a different system does differ.
  const StateSpace a = random_stable_system(5, 1, 1, 1);
  const StateSpace b = random_stable_system(5, 1, 1, 2);
  EXPECT_GT(relative_error(frequency_response_dense(a, 1.0), frequency_response_dense(b, 1.0)),
            1e-3);
}

TEST(FrequencyResponse, StaticGainAndExactPole) {
  Eigen::MatrixXd d(2, 3);
  d << 1, 2, 3, 4, 5, 6;
  const FrequencyResponseEvaluator gain(StateSpace::gain(d));
  EXPECT_EQ(relative_error(gain.at_rad_s(3.0), d.cast<Complex>()), 0.0);
  EXPECT_EQ(relative_error(frequency_response_dense(StateSpace::gain(d), 3.0), d.cast<Complex>()),
            0.0);
  // 1/s at w = 0 is unbounded: reported as +inf, not a made-up number.
  const StateSpace integrator(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1),
                              Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
  const Complex at_zero = FrequencyResponseEvaluator(integrator).at_rad_s(0.0)(0, 0);
  EXPECT_TRUE(std::isinf(at_zero.real()));
  const Complex at_one = FrequencyResponseEvaluator(integrator).at_rad_s(2.0)(0, 0);
  EXPECT_NEAR(at_one.imag(), -0.5, 1e-15);
}

TEST(FrequencyResponse, AtPointAcceptsArbitraryComplexPoints) {
  const StateSpace sys = random_stable_system(8, 2, 2, 8);
  const FrequencyResponseEvaluator evaluator(sys);
  Eigen::MatrixXcd out;
  for (Complex s : {Complex(-0.3, 2.0), Complex(5.0, -1.0), Complex(0.0, 0.0)}) {
    evaluator.at_point(s, out);
    Eigen::MatrixXcd m = -sys.a().cast<Complex>();
    m.diagonal().array() += s;
    const Eigen::MatrixXcd expected =
        sys.c().cast<Complex>() * m.fullPivLu().solve(sys.b().cast<Complex>()) +
        sys.d().cast<Complex>();
    EXPECT_LT(relative_error(out, expected), 1e-12);
  }
}

TEST(FrequencyResponse, ModalFormOnlyForAWellConditionedEigenbasis) {
  // The R-50-sized random system has a well-conditioned eigenbasis.
  const StateSpace sys = discretize(random_stable_system(14, 4, 7, 50, 0.05, 25.0), 0.01);
  EXPECT_TRUE(FrequencyResponseEvaluator(sys).uses_modal_form());
  EXPECT_FALSE(FrequencyResponseEvaluator(sys, Method::kHessenberg).uses_modal_form());
  // A Jordan block is defective: its eigenvectors are parallel, so the modal
  // form is refused and the response is still the exact one,
  // 1/(s+1) + 1/(s+1)^2 for C = [1 1], B = [0; 1].
  Eigen::MatrixXd a(2, 2), b(2, 1), c(1, 2);
  a << -1.0, 1.0, 0.0, -1.0;
  b << 0.0, 1.0;
  c << 1.0, 1.0;
  const StateSpace jordan(a, b, c, Eigen::MatrixXd::Zero(1, 1));
  const FrequencyResponseEvaluator evaluator(jordan);
  EXPECT_FALSE(evaluator.uses_modal_form());
  for (double w : {0.0, 0.3, 1.0, 40.0}) {
    const Complex s(0.0, w);
    const Complex expected = 1.0 / (s + 1.0) + 1.0 / ((s + 1.0) * (s + 1.0));
    EXPECT_LT(std::abs(evaluator.at_rad_s(w)(0, 0) - expected), 1e-15 * std::abs(expected));
  }
}

TEST(FrequencyResponse, ModalTermsThatCancelFallBackToTheHessenbergSolve) {
  // Poles -1 and -1 - delta with nearly parallel eigenvectors (cond(V) ~
  // 2 / delta, accepted): the two modal terms are ~1/delta times G and
  // cancel, so a modal sum would lose ~|s + 1| / delta * eps relative
  // (1e-10 at 100 rad/s). G = 1 / ((s + 1)(s + 1 + delta)) exactly.
  const double delta = 1e-4;
  Eigen::MatrixXd a(2, 2), b(2, 1), c(1, 2);
  a << -1.0, 1.0, 0.0, -1.0 - delta;
  b << 0.0, 1.0;
  c << 1.0, 0.0;
  const StateSpace sys(a, b, c, Eigen::MatrixXd::Zero(1, 1));
  const FrequencyResponseEvaluator evaluator(sys);
  ASSERT_TRUE(evaluator.uses_modal_form());
  for (double w : {0.0, 1.0, 10.0, 100.0, 1000.0}) {
    const Complex s(0.0, w);
    const Complex expected = 1.0 / ((s + 1.0) * (s + 1.0 + delta));
    EXPECT_LT(std::abs(evaluator.at_rad_s(w)(0, 0) - expected), 1e-14 * std::abs(expected))
        << "w = " << w;
  }
}

TEST(FrequencyResponse, ModalFormMatchesTheHessenbergSolveOnTheR50Plant) {
  // Lightly damped discrete poles near z = 1 (the R-50's phugoid-like pairs
  // sit within 1e-3 of the unit circle): both paths agree to rounding.
  const StateSpace sys = discretize(random_stable_system(14, 4, 7, 51, 0.01, 30.0), 0.01);
  const FrequencyResponseEvaluator modal(sys);
  const FrequencyResponseEvaluator hessenberg(sys, Method::kHessenberg);
  ASSERT_TRUE(modal.uses_modal_form());
  double worst = 0.0;
  for (double w : logspace(1e-3, 0.999 * kPi / 0.01, 400)) {
    worst = std::max(worst, relative_error(modal.at_rad_s(w), hessenberg.at_rad_s(w)));
  }
  EXPECT_LT(worst, 1e-11);
  EXPECT_GT(worst, 0.0);  // two different computations
}

// A plant of decoupled blocks (three random dense ones, a defective 2 x 2
// Jordan block, twenty lightly damped modes) in a scrambled state order:
// each block is reduced on its own, the Jordan block to Hessenberg form,
// and the sum agrees with the dense LU.
StateSpace decoupled_plant(unsigned seed) {
  std::vector<StateSpace> parts = {random_stable_system(6, 3, 2, seed, 0.1, 20.0),
                                   random_stable_system(9, 3, 2, seed + 1, 0.5, 80.0),
                                   random_stable_system(4, 3, 2, seed + 2, 1.0, 5.0)};
  std::mt19937 rng(seed);
  Eigen::MatrixXd jordan(2, 2);
  jordan << -2.0, 1.0, 0.0, -2.0;
  parts.emplace_back(jordan, testing::random_matrix(2, 3, rng), testing::random_matrix(2, 2, rng),
                     Eigen::MatrixXd::Zero(2, 3));
  for (int i = 0; i < 20; ++i) {
    const double w = 2.0 * kPi * (10.0 + 2.0 * i);
    Eigen::MatrixXd mode(2, 2);
    mode << 0.0, 1.0, -w * w, -0.04 * w;
    parts.emplace_back(mode, testing::random_matrix(2, 3, rng), testing::random_matrix(2, 2, rng),
                       Eigen::MatrixXd::Zero(2, 3));
  }
  int n = 0;
  for (const StateSpace& p : parts) n += p.num_states();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n), b(n, 3), c(2, n);
  int at = 0;
  for (const StateSpace& p : parts) {
    const int k = p.num_states();
    a.block(at, at, k, k) = p.a();
    b.middleRows(at, k) = p.b();
    c.middleCols(at, k) = p.c();
    at += k;
  }
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = (11 * i) % n;  // n = 61 is prime
  return StateSpace(a(order, order), b(order, Eigen::all), c(Eigen::all, order),
                    testing::random_matrix(2, 3, rng));
}

TEST(FrequencyResponse, DecoupledBlocksAreReducedOneByOne) {
  const StateSpace sys = decoupled_plant(60);
  ASSERT_EQ(sys.num_states(), 61);
  const FrequencyResponseEvaluator evaluator(sys);
  EXPECT_EQ(evaluator.num_blocks(), 24);
  EXPECT_EQ(evaluator.num_modal_blocks(), 23);  // all but the Jordan block
  EXPECT_FALSE(evaluator.uses_modal_form());
  const FrequencyResponseEvaluator hessenberg(sys, Method::kHessenberg);
  EXPECT_EQ(hessenberg.num_modal_blocks(), 0);
  double worst = 0.0, worst_hessenberg = 0.0;
  for (double w : logspace(1e-2, 1e3, 500)) {
    const Eigen::MatrixXcd dense = frequency_response_dense(sys, w);
    worst = std::max(worst, relative_error(evaluator.at_rad_s(w), dense));
    worst_hessenberg = std::max(worst_hessenberg, relative_error(hessenberg.at_rad_s(w), dense));
  }
  EXPECT_LT(worst, 1e-11);
  EXPECT_LT(worst_hessenberg, 1e-11);
  // Discretised (block by block, the blocks stay decoupled): the same.
  const StateSpace discrete = discretize(sys, 0.005);
  const FrequencyResponseEvaluator z_evaluator(discrete);
  EXPECT_EQ(z_evaluator.num_blocks(), 24);
  worst = 0.0;
  for (double w : logspace(1e-2, 0.999 * kPi / 0.005, 500)) {
    worst = std::max(worst, relative_error(z_evaluator.at_rad_s(w), frequency_response_dense(discrete, w)));
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(Logspace, EndPointsAndConstantRatio) {
  const std::vector<double> f = logspace(0.01, 49.9, 1000);
  ASSERT_EQ(f.size(), 1000u);
  EXPECT_EQ(f.front(), 0.01);
  EXPECT_EQ(f.back(), 49.9);
  const double ratio = std::pow(49.9 / 0.01, 1.0 / 999.0);
  for (std::size_t i = 1; i < f.size(); ++i) EXPECT_NEAR(f[i] / f[i - 1], ratio, 1e-12);
  EXPECT_EQ(logspace(2.0, 5.0, 1), std::vector<double>{2.0});
  EXPECT_THROW(logspace(0.0, 1.0, 10), InputError);
  EXPECT_THROW(logspace(1.0, std::nan(""), 10), InputError);
  EXPECT_THROW(logspace(1.0, 2.0, 0), InputError);
}

}  // namespace
}  // namespace aerotune
