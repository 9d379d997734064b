#include "aerotune/lti/state_space.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using Eigen::MatrixXd;

TEST(StateSpace, DimensionMismatchNamesTheMatrix) {
  EXPECT_THAT([] { StateSpace(MatrixXd::Zero(2, 3), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2),
                              MatrixXd::Zero(1, 1)); },
              ThrowsMessage<InputError>(HasSubstr("A is 2x3, expected square")));
  EXPECT_THAT([] { StateSpace(MatrixXd::Zero(2, 2), MatrixXd::Zero(3, 1), MatrixXd::Zero(1, 2),
                              MatrixXd::Zero(1, 1)); },
              ThrowsMessage<InputError>(HasSubstr("B has 3 rows, expected 2")));
  EXPECT_THAT([] { StateSpace(MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 3),
                              MatrixXd::Zero(1, 1)); },
              ThrowsMessage<InputError>(HasSubstr("C has 3 columns, expected 2")));
  EXPECT_THAT([] { StateSpace(MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2),
                              MatrixXd::Zero(2, 1)); },
              ThrowsMessage<InputError>(HasSubstr("D is 2x1, expected 1x1")));
}

TEST(StateSpace, NonFiniteValuesAreRejectedWithTheirPosition) {
  MatrixXd a = MatrixXd::Zero(2, 2);
  a(1, 0) = std::nan("");
  EXPECT_THAT([&] { StateSpace(a, MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1)); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("A(2, 1)"), HasSubstr("not finite"))));
  MatrixXd d = MatrixXd::Zero(1, 1);
  d(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { StateSpace(MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2), d); },
              ThrowsMessage<InputError>(HasSubstr("D(1, 1)")));
  EXPECT_THAT([] { StateSpace(MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 1),
                              MatrixXd::Zero(1, 1), -0.01); },
              ThrowsMessage<InputError>(HasSubstr("sample time")));
  EXPECT_THROW(StateSpace(MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 1),
                          MatrixXd::Zero(1, 1), std::nan("")),
               InputError);
}

TEST(StateSpace, ChannelNamesMustBeUniqueNonEmptyAndCounted) {
  const auto make = [](Channels states, Channels inputs, Channels outputs) {
    return StateSpace(MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2),
                      MatrixXd::Zero(1, 1), 0.0, std::move(states), std::move(inputs),
                      std::move(outputs));
  };
  EXPECT_THAT([&] { make({{"p", ""}, {"p", ""}}, {}, {}); },
              ThrowsMessage<InputError>(HasSubstr("duplicate state name 'p'")));
  EXPECT_THAT([&] { make({}, {{"", ""}}, {}); },
              ThrowsMessage<InputError>(HasSubstr("empty input name")));
  EXPECT_THAT([&] { make({{"p", ""}}, {}, {}); },
              ThrowsMessage<InputError>(HasSubstr("1 state names given for 2 states")));
  const StateSpace ok = make({{"p", "rad/s"}, {"phi", "rad"}}, {{"dlat", ""}}, {});
  EXPECT_EQ(ok.outputs()[0].name, "y1");  // defaults
  EXPECT_EQ(ok.state_index("phi"), 1);
  EXPECT_THAT([&] { ok.state_index("ph1"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("no state named 'ph1'"),
                                              HasSubstr("did you mean 'phi'"))));
}

TEST(StateSpace, GainAndSelect) {
  MatrixXd d(2, 2);
  d << 1, 2, 3, 4;
  const StateSpace g = StateSpace::gain(d, 0.01, {{"a", ""}, {"b", ""}}, {{"x", ""}, {"y", ""}});
  EXPECT_EQ(g.num_states(), 0);
  EXPECT_TRUE(g.is_discrete());
  const StateSpace s = g.select({"b"}, {"y", "x"});
  ASSERT_EQ(s.num_inputs(), 1);
  ASSERT_EQ(s.num_outputs(), 2);
  EXPECT_EQ(s.d()(0, 0), 4.0);
  EXPECT_EQ(s.d()(1, 0), 2.0);
  EXPECT_EQ(s.outputs()[0].name, "y");
  EXPECT_THROW(g.select_indices({2}, {0}), InputError);
}

}  // namespace
}  // namespace aerotune
