#include "aerotune/lti/simulate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/analysis.hpp"
#include "aerotune/lti/discretize.hpp"
#include "lti/test_systems.hpp"

namespace aerotune {
namespace {

using ::testing::HasSubstr;
using Eigen::MatrixXd;

// x[k+1] = a x[k] + b u[k], y = c x[k] + d u[k].
StateSpace scalar(double a, double b, double c, double d, double ts) {
  return StateSpace(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b),
                    MatrixXd::Constant(1, 1, c), MatrixXd::Constant(1, 1, d), ts);
}

TEST(Simulate, FirstOrderStepMatchesClosedForm) {
  // y[k] = c b (1 - a^k)/(1 - a) + d.
  const double a = 0.9, b = 0.5, c = 2.0, d = 0.1, ts = 0.02;
  const SimulationResult r = step_response(scalar(a, b, c, d, ts), 0, 50);
  ASSERT_EQ(r.y.rows(), 50);
  ASSERT_EQ(r.t.size(), 50);
  for (int k = 0; k < 50; ++k) {
    EXPECT_NEAR(r.y(k, 0), c * b * (1 - std::pow(a, k)) / (1 - a) + d, 1e-13) << k;
    EXPECT_NEAR(r.x(k, 0), b * (1 - std::pow(a, k)) / (1 - a), 1e-13) << k;
    EXPECT_DOUBLE_EQ(r.t(k), k * ts);
  }
}

TEST(Simulate, ZohOfFirstOrderSamplesTheContinuousStep) {
  // 3/(s+3) after ZOH: y[k] = 1 - exp(-3 k Ts) exactly at the samples.
  const StateSpace c(MatrixXd::Constant(1, 1, -3.0), MatrixXd::Constant(1, 1, 3.0),
                     MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
  const double ts = 0.01;
  const SimulationResult r = step_response(discretize(c, ts), 0, 200);
  for (int k = 0; k < 200; ++k) EXPECT_NEAR(r.y(k, 0), 1 - std::exp(-3.0 * k * ts), 1e-14) << k;
}

TEST(Simulate, ImpulseIsMarkovParameters) {
  // y[0] = D, y[k] = C A^(k-1) B.
  const StateSpace sys = discretize(testing::random_stable_system(4, 2, 3, 9), 0.05);
  const SimulationResult r = impulse_response(sys, 1, 8);
  EXPECT_LT((r.y.row(0).transpose() - sys.d().col(1)).norm(), 1e-15);
  MatrixXd power = MatrixXd::Identity(4, 4);
  for (int k = 1; k < 8; ++k) {
    const Eigen::VectorXd expected = sys.c() * power * sys.b().col(1);
    EXPECT_LT((r.y.row(k).transpose() - expected).norm(), 1e-13 * (1 + expected.norm())) << k;
    power = power * sys.a();
  }
}

TEST(Simulate, InitialStateAndFinalValue) {
  const StateSpace sys = discretize(testing::random_stable_system(3, 1, 2, 5), 0.1);
  Eigen::VectorXd x0(3);
  x0 << 1.0, -2.0, 0.5;
  const SimulationResult free = simulate(sys, MatrixXd::Zero(5, 1), x0);
  Eigen::VectorXd x = x0;
  for (int k = 0; k < 5; ++k) {
    EXPECT_LT((free.y.row(k).transpose() - sys.c() * x).norm(), 1e-14);
    x = sys.a() * x;
  }
  // A long step settles on the dc gain.
  const SimulationResult settled = step_response(sys, 0, 4000);
  EXPECT_LT((settled.y.row(3999).transpose() - dc_gain(sys).col(0)).norm(), 1e-9);
}

TEST(Simulate, BadInput) {
  const StateSpace c(MatrixXd::Constant(1, 1, -1.0), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                     MatrixXd::Zero(1, 1));
  EXPECT_THAT([&] { step_response(c, 0, 10); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("continuous")));
  const StateSpace d = scalar(0.5, 1, 1, 0, 0.1);
  EXPECT_THAT([&] { simulate(d, MatrixXd::Zero(4, 2)); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("2 columns")));
  EXPECT_THROW(simulate(d, MatrixXd::Zero(4, 1), Eigen::VectorXd::Zero(2)), InputError);
  EXPECT_THROW(step_response(d, 1, 10), InputError);
  EXPECT_THROW(impulse_response(d, -1, 10), InputError);
  EXPECT_THROW(step_response(d, 0, -1), InputError);
  EXPECT_EQ(step_response(d, 0, 0).y.rows(), 0);
}

}  // namespace
}  // namespace aerotune
