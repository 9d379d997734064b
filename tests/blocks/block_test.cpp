// Base-class behaviour: parameter lookup, strong exception safety, tunable
// bounds, feedthrough, clones.
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <memory>

#include "aerotune/blocks/feedforward.hpp"
#include "aerotune/blocks/gain.hpp"
#include "aerotune/blocks/integrator.hpp"
#include "aerotune/blocks/pid.hpp"
#include "aerotune/blocks/pi.hpp"
#include "aerotune/blocks/saturation.hpp"
#include "aerotune/blocks/lag.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

constexpr double kTs = 0.01;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Block, ParameterIndexSuggestsTheNearestName) {
  PidBlock pid("roll.pid", kTs);
  EXPECT_EQ(pid.parameter_index("kD"), 2);
  const std::string m = message_of([&] { pid.parameter_index("kd"); });
  EXPECT_NE(m.find("did you mean 'kD'"), std::string::npos) << m;
  EXPECT_NE(m.find("roll.pid"), std::string::npos) << m;
  const std::string ports = message_of([&] { pid.input_index("e_angel"); });
  EXPECT_NE(ports.find("did you mean 'e_angle'"), std::string::npos) << ports;
  EXPECT_EQ(pid.output_index("u"), 0);
}

// The revision names one realisation: it changes with every rebuild, never
// otherwise (a failed set, set_tunable), a clone keeps it until it changes,
// and two blocks never share one by accident.
TEST(Block, RevisionChangesExactlyWhenTheRealisationIsRebuilt) {
  LagBlock lag("lag", kTs);
  LagBlock other("other", kTs);
  EXPECT_NE(lag.revision(), 0u);
  EXPECT_NE(lag.revision(), other.revision());
  const std::uint64_t r0 = lag.revision();
  lag.set_tunable(0, true, 0.01, 10.0);
  EXPECT_EQ(lag.revision(), r0);
  EXPECT_THROW(lag.set_parameter(0, -0.1), InputError);
  EXPECT_EQ(lag.revision(), r0);
  const std::unique_ptr<Block> copy = lag.clone();
  EXPECT_EQ(copy->revision(), r0);
  lag.set_parameter(0, 0.3);
  const std::uint64_t r1 = lag.revision();
  EXPECT_NE(r1, r0);
  EXPECT_EQ(copy->revision(), r0);
  copy->set_parameter(0, 0.3);  // the same value, but rebuilt on its own
  EXPECT_NE(copy->revision(), r0);
  EXPECT_NE(copy->revision(), r1);
  lag.set_parameters(lag.parameter_values());
  EXPECT_NE(lag.revision(), r1);
}

TEST(Block, InvalidValueThrowsAndLeavesTheBlockUnchanged) {
  LagBlock lag("lag", kTs);
  lag.set_parameter(0, 0.2);
  const StateSpace before = lag.realization();
  const RealizationDerivative d_before = lag.realization_derivative(0);
  const std::string m = message_of([&] { lag.set_parameter(0, -0.1); });
  EXPECT_NE(m.find("tau > 0"), std::string::npos) << m;
  EXPECT_EQ(lag.parameters()[0].value, 0.2);
  EXPECT_EQ(lag.realization().a(), before.a());
  EXPECT_EQ(lag.realization().b(), before.b());
  EXPECT_EQ(lag.realization_derivative(0).da, d_before.da);
  EXPECT_THROW(lag.set_parameter(0, std::nan("")), InputError);
  EXPECT_THROW(lag.set_parameter(0, INFINITY), InputError);
  EXPECT_EQ(lag.parameters()[0].value, 0.2);
}

TEST(Block, PidAntiWindupGainMustKeepTheIntegratorStable) {
  PidBlock pid("pid", kTs);
  EXPECT_EQ(pid.parameters()[3].name, "kaw");
  EXPECT_FALSE(pid.parameters()[3].tunable);
  const std::string m = message_of([&] { pid.set_parameter(3, 250.0); });  // Ts kaw = 2.5
  EXPECT_NE(m.find("kaw < 2/Ts"), std::string::npos) << m;
  EXPECT_THROW(pid.set_parameter(3, -1.0), InputError);
  EXPECT_NO_THROW(pid.set_parameter(3, 0.0));  // no anti-windup is allowed
  PiBlock pi("pi", kTs);
  EXPECT_THROW(pi.set_parameter(2, 200.0), InputError);
}

TEST(Block, SetTunableChecksBounds) {
  FeedforwardBlock ff("ff", kTs);
  ff.set_parameter(2, 1.5);
  EXPECT_THROW(ff.set_tunable(2, true, 2.0, 3.0), InputError);  // start outside
  EXPECT_THROW(ff.set_tunable(2, true, 3.0, 1.0), InputError);  // lower > upper
  EXPECT_TRUE(ff.parameters()[2].tunable);
  EXPECT_EQ(ff.parameters()[2].lower, -1e300);
  ff.set_tunable(2, true, 0.0, 10.0);
  EXPECT_EQ(ff.parameters()[2].lower, 0.0);
  EXPECT_EQ(ff.parameters()[2].upper, 10.0);
  ff.set_tunable(2, false);
  EXPECT_FALSE(ff.parameters()[2].tunable);
}

TEST(Block, FeedthroughIsStructural) {
  // Zero gains now, but D depends on them: an algebraic loop is possible.
  FeedforwardBlock ff("ff", kTs);  // c = 0
  EXPECT_TRUE(ff.has_feedthrough(0, 0));
  PidBlock pid("pid", kTs);  // kP = kD = 0
  EXPECT_TRUE(pid.has_feedthrough(0, 0));
  EXPECT_TRUE(pid.has_feedthrough(1, 0));
  EXPECT_FALSE(pid.has_feedthrough(2, 0));  // aw only drives the integrator
  IntegratorBlock integrator("i", kTs);
  EXPECT_FALSE(integrator.has_feedthrough());
  GainBlock gain("g", kTs);
  EXPECT_TRUE(gain.has_feedthrough());
  SaturationBlock sat("sat", kTs);  // the nonlinear excess feeds through
  EXPECT_TRUE(sat.has_feedthrough(0, 1));
}

TEST(Block, ConstantResponseIsTheStaticBlocksDAndFollowsItsParameters) {
  GainBlock gain("g", kTs);
  gain.set_parameter(0, 2.5);
  const Eigen::MatrixXcd* constant = gain.constant_response();
  ASSERT_NE(constant, nullptr);
  Eigen::MatrixXcd g;
  for (const std::complex<double> z : {std::complex<double>(1.0, 0.0), std::polar(1.0, 0.3)}) {
    gain.frequency_response(z, g);
    ASSERT_EQ(g.rows(), constant->rows());
    ASSERT_EQ(g.cols(), constant->cols());
    EXPECT_EQ((g - *constant).norm(), 0.0);
  }
  EXPECT_EQ((*constant)(0, 0), std::complex<double>(2.5, 0.0));
  // A new value: the same matrix, now holding it.
  gain.set_parameter(0, -4.0);
  EXPECT_EQ(gain.constant_response(), constant);
  EXPECT_EQ((*constant)(0, 0), std::complex<double>(-4.0, 0.0));
  // A block with states has none.
  EXPECT_EQ(IntegratorBlock("i", kTs).constant_response(), nullptr);
}

TEST(Block, CloneIsIndependent) {
  GainBlock gain("g", kTs);
  gain.set_parameter(0, 2.0);
  auto copy = gain.clone();
  copy->set_parameter(0, 5.0);
  EXPECT_EQ(gain.parameters()[0].value, 2.0);
  EXPECT_EQ(copy->parameters()[0].value, 5.0);
  EXPECT_EQ(copy->type(), "gain");
  EXPECT_EQ(copy->name(), "g");
}

TEST(Block, RejectsBadSampleTime) {
  EXPECT_THROW(GainBlock("g", 0.0), InputError);
  EXPECT_THROW(GainBlock("g", -0.01), InputError);
  EXPECT_THROW(IntegratorBlock("i", std::nan("")), InputError);
}

TEST(Saturation, NonlinearMapClampsAndReportsTheExcess) {
  SaturationBlock sat("sat", kTs);
  Eigen::VectorXd v(2);
  v << -0.5, 0.8;
  sat.set_parameters(v);
  EXPECT_EQ(sat.saturate(0.3), 0.3);
  EXPECT_EQ(sat.saturate(1.7), 0.8);
  EXPECT_EQ(sat.saturate(-2.0), -0.5);
  EXPECT_DOUBLE_EQ(sat.excess(1.7), 0.8 - 1.7);
  EXPECT_DOUBLE_EQ(sat.excess(-2.0), 1.5);
  EXPECT_EQ(sat.excess(0.3), 0.0);
  // Linear analysis: identity, excess 0.
  EXPECT_EQ(sat.realization().num_states(), 0);
  EXPECT_EQ(sat.realization().d()(0, 0), 1.0);
  EXPECT_EQ(sat.realization().d()(1, 0), 0.0);
  v << 1.0, 1.0;
  const std::string m = message_of([&] { sat.set_parameters(v); });
  EXPECT_NE(m.find("lower < upper"), std::string::npos) << m;
  EXPECT_EQ(sat.lower(), -0.5);
}

}  // namespace
}  // namespace aerotune
