#include "aerotune/core/constants.hpp"
#include "aerotune/lti/discretize.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/analysis.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "lti/test_systems.hpp"

namespace aerotune {
namespace {

using ::testing::HasSubstr;
using testing::random_stable_system;
using testing::relative_error;
using Complex = std::complex<double>;

StateSpace first_order(double a) {
  return StateSpace(Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Constant(1, 1, a),
                    Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1), 0.0,
                    {{"y_state", "m"}}, {{"cmd", "V"}}, {{"pos", "m"}});
}

// wn^2 / (s^2 + 2 zeta wn s + wn^2).
StateSpace second_order(double wn, double zeta) {
  Eigen::MatrixXd a(2, 2), b(2, 1), c(1, 2);
  a << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
  b << 0.0, wn * wn;
  c << 1.0, 0.0;
  return StateSpace(a, b, c, Eigen::MatrixXd::Zero(1, 1));
}

TEST(Discretize, FirstOrderZeroOrderHoldClosedForm) {
  // a/(s+a) held over Ts: pole exp(-a Ts), input gain 1 - exp(-a Ts).
  for (double a : {0.5, 3.0, 40.0}) {
    for (double ts : {0.001, 0.01, 0.2}) {
      const StateSpace d = discretize(first_order(a), ts);
      const double pole = std::exp(-a * ts);
      EXPECT_NEAR(d.a()(0, 0), pole, 1e-15);
      EXPECT_NEAR(d.b()(0, 0) * d.c()(0, 0), 1.0 - pole, 1e-15);
      const auto p = poles(d);
      ASSERT_EQ(p.size(), 1u);
      EXPECT_NEAR(p[0].value.real(), pole, 1e-15);
      EXPECT_NEAR(p[0].wn_rad_s, a, 1e-9 * a);  // -log(z)/Ts recovers a
      // (1 - Bd C)/(1 - Ad) loses about eps/(a Ts) to cancellation.
      EXPECT_NEAR(dc_gain(d)(0, 0), 1.0, 1e-15 / (a * ts) + 4e-16);
      EXPECT_EQ(d.sample_time(), ts);
    }
  }
}

TEST(Discretize, DoubleIntegratorZeroOrderHoldClosedForm) {
  // x'' = u: Ad = [[1, T], [0, 1]], Bd = [T^2/2; T].
  Eigen::MatrixXd a(2, 2), b(2, 1);
  a << 0, 1, 0, 0;
  b << 0, 1;
  const double ts = 0.05;
  const StateSpace d =
      discretize(StateSpace(a, b, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 1)), ts);
  Eigen::MatrixXd ad(2, 2), bd(2, 1);
  ad << 1, ts, 0, 1;
  bd << ts * ts / 2, ts;
  EXPECT_LT((d.a() - ad).norm(), 1e-15);
  EXPECT_LT((d.b() - bd).norm(), 1e-15);
}

TEST(Discretize, KeepsChannelNamesAndUnits) {
  for (auto method : {DiscretizationMethod::kZeroOrderHold, DiscretizationMethod::kTustin}) {
    DiscretizationOptions options;
    options.method = method;
    const StateSpace d = discretize(first_order(2.0), 0.01, options);
    EXPECT_EQ(d.states()[0].name, "y_state");
    EXPECT_EQ(d.states()[0].unit, "m");
    EXPECT_EQ(d.inputs()[0].name, "cmd");
    EXPECT_EQ(d.inputs()[0].unit, "V");
    EXPECT_EQ(d.outputs()[0].name, "pos");
    EXPECT_EQ(d.outputs()[0].unit, "m");
  }
}

TEST(Discretize, TustinFirstOrderClosedForm) {
  // s = (2/T)(z-1)/(z+1) maps the pole -a to (1 - aT/2)/(1 + aT/2); dc gain kept.
  const double a = 3.0;
  const double ts = 0.1;
  DiscretizationOptions options;
  options.method = DiscretizationMethod::kTustin;
  const StateSpace d = discretize(first_order(a), ts, options);
  EXPECT_NEAR(d.a()(0, 0), (1 - a * ts / 2) / (1 + a * ts / 2), 1e-15);
  EXPECT_NEAR(dc_gain(d)(0, 0), 1.0, 1e-14);
  // G_d(e^{jwT}) = G_c(j (2/T) tan(wT/2)) at every frequency.
  const FrequencyResponseEvaluator discrete(d);
  const FrequencyResponseEvaluator continuous(first_order(a));
  for (double w : {0.1, 1.0, 10.0, 30.0}) {
    const double warped = 2.0 / ts * std::tan(w * ts / 2.0);
    EXPECT_LT(std::abs(discrete.at_rad_s(w)(0, 0) - continuous.at_rad_s(warped)(0, 0)), 1e-14);
  }
}

TEST(Discretize, TustinPrewarpMatchesContinuousAtPrewarpFrequency) {
  // The R-50 roll notch frequency, 10 ms: without pre-warp the lightly damped
  // peak moves; with it the response at w0 is the continuous one exactly.
  const double w0 = 11.88;
  const StateSpace c = second_order(w0, 0.2241);
  const Complex expected = FrequencyResponseEvaluator(c).at_rad_s(w0)(0, 0);
  for (double ts : {0.01, 0.05}) {
    DiscretizationOptions options;
    options.method = DiscretizationMethod::kTustin;
    const Complex plain = FrequencyResponseEvaluator(discretize(c, ts, options)).at_rad_s(w0)(0, 0);
    options.prewarp_rad_s = w0;
    const Complex warped = FrequencyResponseEvaluator(discretize(c, ts, options)).at_rad_s(w0)(0, 0);
    EXPECT_LT(std::abs(warped - expected), 1e-12 * std::abs(expected)) << "Ts " << ts;
    EXPECT_GT(std::abs(plain - expected), 1e-3 * std::abs(expected)) << "Ts " << ts;
  }
}

TEST(Discretize, ZeroOrderHoldMatchesSampledStepResponse) {
  // ZOH is exact for step inputs: Ad^k equals exp(A k Ts) for a random system.
  const StateSpace c = random_stable_system(6, 2, 2, 21);
  const double ts = 0.03;
  const StateSpace d = discretize(c, ts);
  Eigen::MatrixXd power = Eigen::MatrixXd::Identity(6, 6);
  for (int k = 0; k < 10; ++k) power = power * d.a();
  Eigen::MatrixXd direct = c.a() * (10 * ts);
  // exp via eigen-decomposition, independent of the augmented-matrix path.
  const Eigen::EigenSolver<Eigen::MatrixXd> es(direct);
  const Eigen::MatrixXcd v = es.eigenvectors();
  const Eigen::MatrixXcd e =
      v * es.eigenvalues().array().exp().matrix().asDiagonal() * v.inverse();
  EXPECT_LT(relative_error(power.cast<Complex>(), e), 1e-11);
}

TEST(Discretize, ZeroOrderHoldBlockByBlockMatchesTheWholeExponential) {
  // Two decoupled blocks, interleaved in the state order: the ZOH of each
  // block alone is the exponential of the whole augmented matrix.
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(5, 5), b(5, 2), c = Eigen::MatrixXd::Ones(1, 5);
  a(0, 0) = -1.0;
  a(0, 2) = 3.0;
  a(2, 0) = -40.0;
  a(2, 2) = -0.5;
  a(4, 2) = 2.0;  // block {0, 2, 4}
  a(1, 3) = 1.0;
  a(3, 1) = -900.0;
  a(3, 3) = -1.2;  // block {1, 3}, a lightly damped mode
  b << 1.0, 0.0, 0.5, 2.0, -1.0, 0.0, 0.0, 3.0, 0.3, 0.0;
  const StateSpace sys(a, b, c, Eigen::MatrixXd::Zero(1, 2));
  const double ts = 0.01;
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(7, 7);
  augmented.topLeftCorner(5, 5) = a * ts;
  augmented.topRightCorner(5, 2) = b * ts;
  const Eigen::MatrixXd e = augmented.exp();
  const StateSpace d = discretize(sys, ts);
  EXPECT_LT((d.a() - e.topLeftCorner(5, 5)).norm(), 1e-14 * e.norm());
  EXPECT_LT((d.b() - e.topRightCorner(5, 2)).norm(), 1e-14 * e.norm());
  // The blocks stay decoupled: no entry between them.
  for (int i : {1, 3}) {
    for (int j : {0, 2, 4}) {
      EXPECT_EQ(d.a()(i, j), 0.0);
      EXPECT_EQ(d.a()(j, i), 0.0);
    }
  }
}

TEST(InputDelay, MultipliesResponseByZToTheMinusD) {
  const double ts = 0.01;
  const StateSpace d = discretize(random_stable_system(5, 3, 2, 4), ts);
  for (int samples : {1, 2, 5}) {
    const StateSpace delayed = add_input_delay(d, samples);
    EXPECT_EQ(delayed.num_states(), 5 + 3 * samples);
    const FrequencyResponseEvaluator plain(d);
    const FrequencyResponseEvaluator late(delayed);
    for (double w : {0.0, 1.0, 30.0, 300.0}) {
      const Complex z_minus_d = std::exp(Complex(0.0, -w * ts * samples));
      EXPECT_LT(relative_error(late.at_rad_s(w), (plain.at_rad_s(w) * z_minus_d).eval()), 1e-12)
          << samples << " samples, w " << w;
    }
  }
}

TEST(InputDelay, StateNamesUnitsAndRepeatedDelays) {
  const StateSpace d = discretize(first_order(2.0), 0.01);
  const StateSpace once = add_input_delay(d, 2);
  ASSERT_EQ(once.num_states(), 3);
  EXPECT_EQ(once.states()[0].name, "y_state");
  EXPECT_EQ(once.states()[1].name, "cmd.delay1");
  EXPECT_EQ(once.states()[2].name, "cmd.delay2");
  EXPECT_EQ(once.states()[1].unit, "V");
  EXPECT_EQ(once.inputs()[0].name, "cmd");
  // Delaying again: the older samples move up in name.
  const StateSpace twice = add_input_delay(once, 1);
  ASSERT_EQ(twice.num_states(), 4);
  EXPECT_EQ(twice.states()[1].name, "cmd.delay2");
  EXPECT_EQ(twice.states()[2].name, "cmd.delay3");
  EXPECT_EQ(twice.states()[3].name, "cmd.delay1");
  // Same as one delay of three.
  const FrequencyResponseEvaluator three(add_input_delay(d, 3));
  EXPECT_LT(relative_error(FrequencyResponseEvaluator(twice).at_rad_s(7.0), three.at_rad_s(7.0)),
            1e-13);
  // Through discretize: the same system.
  DiscretizationOptions options;
  options.input_delay_samples = 2;
  const StateSpace via_options = discretize(first_order(2.0), 0.01, options);
  EXPECT_EQ((via_options.a() - once.a()).norm(), 0.0);
  EXPECT_EQ(via_options.states()[2].name, "cmd.delay2");
  EXPECT_EQ(add_input_delay(d, 0).num_states(), 1);
}

TEST(Discretize, BadInputThrowsInputError) {
  const StateSpace c = first_order(1.0);
  const StateSpace d = discretize(c, 0.01);
  EXPECT_THAT([&] { discretize(d, 0.01); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("already discrete")));
  EXPECT_THAT([&] { discretize(c, 0.0); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("sample time")));
  EXPECT_THROW(discretize(c, std::nan("")), InputError);
  DiscretizationOptions options;
  options.prewarp_rad_s = 10.0;  // with ZOH
  EXPECT_THAT([&] { discretize(c, 0.01, options); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("Tustin only")));
  options.method = DiscretizationMethod::kTustin;
  options.prewarp_rad_s = kPi / 0.01;
  EXPECT_THAT([&] { discretize(c, 0.01, options); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("Nyquist")));
  options.prewarp_rad_s = -1.0;
  EXPECT_THROW(discretize(c, 0.01, options), InputError);
  options = {};
  options.input_delay_samples = -1;
  EXPECT_THROW(discretize(c, 0.01, options), InputError);
  EXPECT_THAT([&] { add_input_delay(c, 1); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("continuous")));
  EXPECT_THROW(add_input_delay(d, -2), InputError);
}

TEST(Discretize, TustinSingularAtTheMapPole) {
  // A pole at s = 2/Ts makes I - (Ts/2) A singular.
  const double ts = 0.1;
  const StateSpace c(Eigen::MatrixXd::Constant(1, 1, 2.0 / ts), Eigen::MatrixXd::Ones(1, 1),
                     Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
  DiscretizationOptions options;
  options.method = DiscretizationMethod::kTustin;
  EXPECT_THROW(discretize(c, ts, options), NumericalError);
}

TEST(Discretize, MethodNames) {
  EXPECT_STREQ(to_string(DiscretizationMethod::kZeroOrderHold), "zoh");
  EXPECT_STREQ(to_string(DiscretizationMethod::kTustin), "tustin");
}

}  // namespace
}  // namespace aerotune
