#include "aerotune/lti/interconnect.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "lti/test_systems.hpp"

namespace aerotune {
namespace {

using ::testing::HasSubstr;
using testing::random_stable_system;
using testing::relative_error;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

const std::vector<double> kFrequencies = {0.0, 0.3, 2.0, 15.0, 200.0};

MatrixXcd at(const StateSpace& sys, double w) { return frequency_response_dense(sys, w); }

TEST(Feedback, UnityFeedbackOfFirstOrderGivesOneOverSPlusTwo) {
  const StateSpace g(MatrixXd::Constant(1, 1, -1.0), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                     MatrixXd::Zero(1, 1));
  const StateSpace closed = feedback(g, StateSpace::gain(MatrixXd::Ones(1, 1)));
  ASSERT_EQ(closed.num_states(), 1);
  EXPECT_DOUBLE_EQ(closed.a()(0, 0), -2.0);
  EXPECT_DOUBLE_EQ(closed.b()(0, 0) * closed.c()(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(closed.d()(0, 0), 0.0);
  for (double w : kFrequencies) {
    const std::complex<double> expected = 1.0 / std::complex<double>(2.0, w);
    EXPECT_LT(std::abs(at(closed, w)(0, 0) - expected), 1e-15);
  }
  // Positive feedback: 1/(s + 1 - 1) = 1/s.
  EXPECT_NEAR(feedback(g, StateSpace::gain(MatrixXd::Ones(1, 1)), +1).a()(0, 0), 0.0, 1e-15);
}

TEST(Feedback, MimoMatchesClosedLoopFormula) {
  // y = (I - sign G H)^-1 G r at each frequency, with direct feedthrough in both.
  const StateSpace g = random_stable_system(5, 2, 3, 31);
  const StateSpace h = random_stable_system(3, 3, 2, 32);
  for (int sign : {-1, 1}) {
    const StateSpace closed = feedback(g, h, sign);
    EXPECT_EQ(closed.num_states(), 8);
    EXPECT_EQ(closed.num_inputs(), 2);
    EXPECT_EQ(closed.num_outputs(), 3);
    for (double w : kFrequencies) {
      const MatrixXcd gw = at(g, w);
      const MatrixXcd hw = at(h, w);
      const MatrixXcd expected =
          (MatrixXcd::Identity(3, 3) - static_cast<double>(sign) * gw * hw).fullPivLu().solve(gw);
      EXPECT_LT(relative_error(at(closed, w), expected), 1e-11) << "sign " << sign << " w " << w;
    }
  }
  EXPECT_EQ(feedback(g, h).inputs()[0].name, g.inputs()[0].name);
}

TEST(Feedback, SingularAlgebraicLoopIsANumericalError) {
  const StateSpace one = StateSpace::gain(MatrixXd::Ones(1, 1));
  EXPECT_THAT([&] { feedback(one, one, +1); },
              ::testing::ThrowsMessage<NumericalError>(HasSubstr("algebraic loop")));
  EXPECT_NO_THROW(feedback(one, one, -1));  // 1/(1+1)
  EXPECT_NEAR(feedback(one, one, -1).d()(0, 0), 0.5, 1e-15);
  EXPECT_THROW(feedback(one, one, 2), InputError);
}

TEST(Interconnect, SeriesParallelAppendMatchFrequencyResponses) {
  for (double ts : {0.0, 0.01}) {
    StateSpace g1 = random_stable_system(4, 2, 3, 41);
    StateSpace g2 = random_stable_system(3, 3, 2, 42);
    StateSpace g3 = random_stable_system(2, 2, 3, 43);
    if (ts > 0) {
      g1 = discretize(g1, ts);
      g2 = discretize(g2, ts);
      g3 = discretize(g3, ts);
    }
    const StateSpace s = series(g1, g2);
    const StateSpace p = parallel(g1, g3);
    const StateSpace a = append(g1, g2);
    EXPECT_EQ(s.sample_time(), ts);
    for (double w : kFrequencies) {
      EXPECT_LT(relative_error(at(s, w), (at(g2, w) * at(g1, w)).eval()), 1e-12);
      EXPECT_LT(relative_error(at(p, w), (at(g1, w) + at(g3, w)).eval()), 1e-12);
      MatrixXcd block = MatrixXcd::Zero(5, 5);
      block.topLeftCorner(3, 2) = at(g1, w);
      block.bottomRightCorner(2, 3) = at(g2, w);
      EXPECT_LT(relative_error(at(a, w), block), 1e-12);
    }
    // Dimensions of the wrong kind.
    EXPECT_THROW(series(g1, g1), InputError);
    EXPECT_THROW(parallel(g1, g2), InputError);
    EXPECT_THROW(feedback(g1, g1), InputError);
  }
}

TEST(Interconnect, NamesAreCarriedAndKeptUnique) {
  const StateSpace g1(MatrixXd::Constant(1, 1, -1.0), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                      MatrixXd::Zero(1, 1), 0.0, {{"x", "m"}}, {{"u", "N"}}, {{"y", "m"}});
  const StateSpace s = series(g1, g1);
  ASSERT_EQ(s.num_states(), 2);
  EXPECT_EQ(s.states()[0].name, "x");
  EXPECT_EQ(s.states()[1].name, "2.x");
  EXPECT_EQ(s.states()[1].unit, "m");
  EXPECT_EQ(s.inputs()[0].name, "u");
  EXPECT_EQ(s.outputs()[0].name, "y");
  const StateSpace a = append(s, g1);
  EXPECT_EQ(a.states()[2].name, "2.2.x");  // "x" and "2.x" are both taken
  EXPECT_EQ(a.inputs()[1].name, "2.u");
  EXPECT_EQ(a.outputs()[1].name, "2.y");
}

TEST(Interconnect, SampleTimesMustMatch) {
  const StateSpace c = random_stable_system(2, 1, 1, 1);
  const StateSpace d = discretize(c, 0.01);
  const StateSpace d2 = discretize(c, 0.02);
  EXPECT_THAT([&] { series(c, d); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("sample times differ")));
  EXPECT_THROW(parallel(d, d2), InputError);
  EXPECT_THROW(append(c, d), InputError);
  EXPECT_THROW(feedback(d, c), InputError);
  EXPECT_NO_THROW(feedback(d, StateSpace::gain(MatrixXd::Ones(1, 1), 0.01)));
}

}  // namespace
}  // namespace aerotune
