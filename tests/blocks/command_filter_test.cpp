// The command filter's discrete step response is the continuous one sampled
// (ZOH is exact for a held step), so the source's t90 column holds.
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/blocks/command_filter.hpp"

namespace aerotune {
namespace {

constexpr double kTs = 0.01;

struct Step {
  std::vector<double> ref, rate;
};

Step step_response(const Block& block, int samples) {
  const StateSpace& r = block.realization();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(r.num_states());
  const Eigen::VectorXd u = Eigen::VectorXd::Ones(1);
  Step s;
  for (int k = 0; k < samples; ++k) {
    const Eigen::VectorXd y = r.c() * x + r.d() * u;
    s.ref.push_back(y[0]);
    s.rate.push_back(y[1]);
    x = r.a() * x + r.b() * u;
  }
  return s;
}

// Time where y first reaches 0.9, linearly interpolated between samples.
double t90(const std::vector<double>& y) {
  for (std::size_t k = 1; k < y.size(); ++k) {
    if (y[k] >= 0.9) return kTs * ((k - 1) + (0.9 - y[k - 1]) / (y[k] - y[k - 1]));
  }
  return NAN;
}

TEST(CommandFilter, T90MatchesTheSourceTable) {
  // t90 = 3.8897 / w for a critically damped second-order system.
  const std::vector<std::pair<double, double>> table = {{1.3, 0.476}, {1.5, 0.413}, {0.8, 0.774}};
  for (const auto& [wn, expected] : table) {
    CommandFilterBlock block("cf", kTs);
    block.set_parameter(block.parameter_index("wn"), wn);
    const double t = t90(step_response(block, 300).ref);
    EXPECT_NEAR(t, expected, 0.01) << "wn = " << wn;
    EXPECT_NEAR(t, 3.8897 / (2.0 * kPi * wn), 0.01) << "wn = " << wn;
  }
}

TEST(CommandFilter, SamplesEqualTheContinuousCriticallyDampedStep) {
  for (double wn : {0.8, 1.3, 1.5, 5.0}) {
    CommandFilterBlock block("cf", kTs);
    block.set_parameter(0, wn);
    const double w = 2.0 * kPi * wn;
    const Step s = step_response(block, 400);
    for (std::size_t k = 0; k < s.ref.size(); ++k) {
      const double t = kTs * k;
      ASSERT_NEAR(s.ref[k], 1.0 - (1.0 + w * t) * std::exp(-w * t), 1e-12) << "k = " << k;
      // rate = d ref/dt = w^2 t e^{-w t}: the filter's own rate state.
      ASSERT_NEAR(s.rate[k], w * w * t * std::exp(-w * t), 1e-12 * w) << "k = " << k;
    }
  }
}

TEST(CommandFilter, UnderdampedSamplesEqualTheContinuousStep) {
  const double wn = 1.1, zeta = 0.4;
  CommandFilterBlock block("cf", kTs);
  Eigen::VectorXd v(2);
  v << wn, zeta;
  block.set_parameters(v);
  const double w = 2.0 * kPi * wn, wd = w * std::sqrt(1.0 - zeta * zeta);
  const Step s = step_response(block, 400);
  for (std::size_t k = 0; k < s.ref.size(); ++k) {
    const double t = kTs * k;
    const double e = std::exp(-zeta * w * t);
    const double ref = 1.0 - e * (std::cos(wd * t) + zeta * w / wd * std::sin(wd * t));
    ASSERT_NEAR(s.ref[k], ref, 1e-12) << "k = " << k;
    ASSERT_NEAR(s.rate[k], e * w * w / wd * std::sin(wd * t), 1e-12 * w) << "k = " << k;
  }
}

TEST(CommandFilter, RejectsInvalidValuesNamingTheConstraint) {
  CommandFilterBlock block("roll.cf", kTs);
  try {
    block.set_parameter(0, 0.0);
    FAIL() << "wn = 0 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wn > 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("roll.cf"), std::string::npos) << e.what();
  }
  EXPECT_THROW(block.set_parameter(1, -0.1), InputError);
  EXPECT_EQ(block.parameters()[0].unit, "Hz");
}

}  // namespace
}  // namespace aerotune
