// Each block's frequency response against its closed-form transfer function
// at points on the unit circle.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "aerotune/core/constants.hpp"
#include "aerotune/blocks/command_filter.hpp"
#include "aerotune/blocks/delay.hpp"
#include "aerotune/blocks/factory.hpp"
#include "aerotune/blocks/feedforward.hpp"
#include "aerotune/blocks/gain.hpp"
#include "aerotune/blocks/integrator.hpp"
#include "aerotune/blocks/lag.hpp"
#include "aerotune/blocks/notch.hpp"
#include "aerotune/blocks/pi.hpp"
#include "aerotune/blocks/pid.hpp"
#include "aerotune/blocks/plant.hpp"
#include "aerotune/blocks/saturation.hpp"
#include "aerotune/blocks/sum.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

using Complex = std::complex<double>;
constexpr double kTs = 0.01;
const Complex kJ(0.0, 1.0);

// Points on the unit circle from low frequency to near Nyquist.
std::vector<Complex> unit_circle_points() {
  std::vector<Complex> z;
  for (double w : {0.05, 0.7, 6.0, 40.0, 150.0, 310.0}) z.push_back(std::exp(kJ * w * kTs));
  return z;
}

void expect_near(Complex actual, Complex expected, double rel = 1e-12) {
  EXPECT_LE(std::abs(actual - expected), rel * std::max(1.0, std::abs(expected)))
      << "actual " << actual << " expected " << expected;
}

Eigen::MatrixXcd response(const Block& block, Complex z) {
  Eigen::MatrixXcd g;
  block.frequency_response(z, g);
  EXPECT_EQ(g.rows(), static_cast<Eigen::Index>(block.outputs().size()));
  EXPECT_EQ(g.cols(), static_cast<Eigen::Index>(block.inputs().size()));
  return g;
}

TEST(ClosedForm, Gain) {
  GainBlock block("g", kTs);
  block.set_parameter(0, -2.5);
  for (Complex z : unit_circle_points()) expect_near(response(block, z)(0, 0), -2.5);
}

TEST(ClosedForm, SumSignsAndNames) {
  SumBlock block("s", kTs, {1.0, -1.0, 1.0}, {"ref", "meas", "ff"});
  EXPECT_EQ(block.inputs()[1].name, "meas");
  EXPECT_EQ(block.outputs()[0].name, "out");
  const auto g = response(block, unit_circle_points()[2]);
  expect_near(g(0, 0), 1.0);
  expect_near(g(0, 1), -1.0);
  expect_near(g(0, 2), 1.0);
  SumBlock numbered("s2", kTs, {-1.0, -1.0});
  EXPECT_EQ(numbered.inputs()[0].name, "in1");
  EXPECT_EQ(numbered.inputs()[1].name, "in2");
}

TEST(ClosedForm, Integrator) {
  IntegratorBlock block("i", kTs);
  for (Complex z : unit_circle_points()) expect_near(response(block, z)(0, 0), kTs / (z - 1.0));
}

TEST(ClosedForm, IntegratorIsTheSumOfEarlierSamples) {
  IntegratorBlock block("i", kTs);
  const auto& r = block.realization();
  // Unit step in: y[k] = Ts * k (samples 0..k-1), y[0] = 0.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  for (int k = 0; k < 5; ++k) {
    const double y = (r.c() * x + r.d() * Eigen::VectorXd::Ones(1))(0);
    EXPECT_NEAR(y, kTs * k, 1e-15);
    x = r.a() * x + r.b() * Eigen::VectorXd::Ones(1);
  }
}

TEST(ClosedForm, Delay) {
  DelayBlock block("d", kTs);
  for (Complex z : unit_circle_points()) expect_near(response(block, z)(0, 0), 1.0 / z);
}

TEST(ClosedForm, Pid) {
  PidBlock block("pid", kTs);
  const double kp = 0.8, ki = 1.7, kd = 0.12, kaw = 7.0;
  Eigen::VectorXd v(4);
  v << kp, ki, kd, kaw;
  block.set_parameters(v);
  EXPECT_EQ(block.inputs()[0].name, "e_angle");
  EXPECT_EQ(block.inputs()[1].name, "e_rate");
  EXPECT_EQ(block.inputs()[2].name, "aw");
  EXPECT_EQ(block.outputs()[0].name, "u");
  for (Complex z : unit_circle_points()) {
    const auto g = response(block, z);
    expect_near(g(0, 0), kp + ki * kTs / (z - 1.0));
    expect_near(g(0, 1), kd);
    expect_near(g(0, 2), kaw * kTs / (z - 1.0));
  }
}

TEST(ClosedForm, Pi) {
  PiBlock block("pi", kTs);
  Eigen::VectorXd v(3);
  v << 0.4, 2.2, 5.0;
  block.set_parameters(v);
  EXPECT_EQ(block.inputs()[0].name, "e");
  EXPECT_EQ(block.inputs()[1].name, "aw");
  for (Complex z : unit_circle_points()) {
    const auto g = response(block, z);
    expect_near(g(0, 0), 0.4 + 2.2 * kTs / (z - 1.0));
    expect_near(g(0, 1), 5.0 * kTs / (z - 1.0));
  }
}

TEST(ClosedForm, Feedforward) {
  FeedforwardBlock block("ff", kTs);
  const double a = 0.93, b = 0.71, c = 2.4;
  Eigen::VectorXd v(3);
  v << a, b, c;
  block.set_parameters(v);
  for (Complex z : unit_circle_points()) {
    expect_near(response(block, z)(0, 0), c * (z - a) / (z - b));
  }
}

TEST(ClosedForm, Lag) {
  LagBlock block("lag", kTs);
  const double tau = 0.037;
  block.set_parameter(0, tau);
  const double r = std::exp(-kTs / tau);
  for (Complex z : unit_circle_points()) {
    expect_near(response(block, z)(0, 0), (1.0 - r) / (z - r));
  }
}

// ZOH of the critically damped filter: the z-transform of the sampled step
// s[k] = 1 - (1 + w k Ts) r^k, r = exp(-w Ts), times (z - 1)/z.
TEST(ClosedForm, CommandFilterCriticallyDamped) {
  for (double wn : {0.8, 1.3, 1.5, 7.0}) {
    CommandFilterBlock block("cf", kTs);
    block.set_parameter(0, wn);
    const double w = 2.0 * kPi * wn;
    const double r = std::exp(-w * kTs);
    for (Complex z : unit_circle_points()) {
      const auto g = response(block, z);
      const Complex ref =
          1.0 - (z - 1.0) / (z - r) - w * kTs * r * (z - 1.0) / ((z - r) * (z - r));
      const Complex rate = w * w * kTs * r * (z - 1.0) / ((z - r) * (z - r));
      expect_near(g(0, 0), ref, 1e-11);
      expect_near(g(1, 0), rate, 1e-11);
    }
  }
}

// Tustin pre-warped at wz: N(z) = N_c(s) at s = k (z-1)/(z+1), k = wz/tan(wz Ts/2).
TEST(ClosedForm, Notch) {
  NotchBlock block("notch", kTs);
  const double wz = 8.366, zz = 0.2032, wp = 30.0, zp = 0.7;
  Eigen::VectorXd v(4);
  v << wz, zz, wp, zp;
  block.set_parameters(v);
  const double k = wz / std::tan(wz * kTs / 2.0);
  for (Complex z : unit_circle_points()) {
    const Complex s = k * (z - 1.0) / (z + 1.0);
    const Complex n = (wp * wp / (wz * wz)) * (s * s + 2.0 * zz * wz * s + wz * wz) /
                      (s * s + 2.0 * zp * wp * s + wp * wp);
    expect_near(response(block, z)(0, 0), n, 1e-11);
  }
}

TEST(ClosedForm, SaturationIsIdentityInLinearAnalysis) {
  SaturationBlock block("sat", kTs);
  for (Complex z : unit_circle_points()) {
    const auto g = response(block, z);
    expect_near(g(0, 0), 1.0);  // out = in
    expect_near(g(1, 0), 0.0);  // excess = 0
  }
}

TEST(ClosedForm, ContinuousPlantIsZohDiscretised) {
  // G(s) = [1/(s + a); 3/(s + a)] -> ZOH (1 - e^{-aT})/a / (z - e^{-aT}).
  const double a = 2.5;
  StateSpace model(Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Ones(1, 1),
                   (Eigen::MatrixXd(2, 1) << 1.0, 3.0).finished(), Eigen::MatrixXd::Zero(2, 1),
                   0.0, {{"x", ""}}, {{"dlat", "%"}}, {{"phi", "rad"}, {"p", "rad/s"}});
  PlantBlock block("plant", kTs, model);
  EXPECT_EQ(block.inputs()[0].name, "dlat");
  EXPECT_EQ(block.outputs()[1].name, "p");
  EXPECT_EQ(block.outputs()[1].unit, "rad/s");
  const double r = std::exp(-a * kTs);
  for (Complex z : unit_circle_points()) {
    const auto g = response(block, z);
    expect_near(g(0, 0), (1.0 - r) / a / (z - r));
    expect_near(g(1, 0), 3.0 * (1.0 - r) / a / (z - r));
  }
}

TEST(ClosedForm, DiscretePlantAtTheSameRateIsTakenAsIs) {
  StateSpace model(Eigen::MatrixXd::Constant(1, 1, 0.5), Eigen::MatrixXd::Ones(1, 1),
                   Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Constant(1, 1, 0.25), kTs);
  PlantBlock block("plant", kTs, model);
  EXPECT_EQ(block.realization().a(), model.a());
  for (Complex z : unit_circle_points()) {
    expect_near(response(block, z)(0, 0), 0.25 + 1.0 / (z - 0.5));
  }
  StateSpace other(model.a(), model.b(), model.c(), model.d(), 0.02);
  EXPECT_THROW(PlantBlock("plant", kTs, other), InputError);
}

}  // namespace
}  // namespace aerotune
