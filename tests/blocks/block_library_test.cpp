// The PID's forms and discretisations and the filter and MIMO blocks
// against their closed-form transfer functions: a textbook discretisation
// (s -> 1/F(z) for the PID, Tustin s = k (z - 1)/(z + 1) for the filters,
// the ZOH formula for a first-order lag) evaluated independently of the
// blocks' realisations.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <string>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/blocks/integration_method.hpp"
#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

using Complex = std::complex<double>;
constexpr double kTs = 0.004;  // 250 Hz
const Complex kJ(0.0, 1.0);

std::vector<Complex> unit_circle_points() {
  std::vector<Complex> z;
  for (double w : {0.05, 0.7, 6.0, 40.0, 150.0, 500.0, 780.0}) z.push_back(std::exp(kJ * w * kTs));
  return z;
}

void expect_near(Complex actual, Complex expected, double rel = 1e-12) {
  EXPECT_LE(std::abs(actual - expected), rel * std::max(1.0, std::abs(expected)))
      << "actual " << actual << " expected " << expected;
}

ParameterOverride set(const std::string& name, double v) {
  ParameterOverride o;
  o.name = name;
  o.value = v;
  return o;
}

std::unique_ptr<Block> make(const std::string& type, std::vector<BlockOption> options,
                            std::vector<ParameterOverride> parameters = {}) {
  BlockSpec spec;
  spec.type = type;
  spec.name = "b";
  spec.sample_time = kTs;
  spec.options = std::move(options);
  spec.parameters = std::move(parameters);
  return make_block(spec);
}

Eigen::MatrixXcd response(const Block& block, Complex z) {
  Eigen::MatrixXcd g;
  block.frequency_response(z, g);
  return g;
}

// F(z) = Ts (alpha z + 1 - alpha)/(z - 1), the integral.
Complex integral(Complex z, double alpha) { return kTs * (alpha * z + 1.0 - alpha) / (z - 1.0); }

bool message_has(const std::function<void()>& f, const std::string& text) {
  try {
    f();
  } catch (const InputError& e) {
    if (std::string(e.what()).find(text) != std::string::npos) return true;
    ADD_FAILURE() << e.what();
    return false;
  }
  ADD_FAILURE() << "no InputError";
  return false;
}

TEST(Pid, DefaultFormIsTheSourcesRealisationExactly) {
  const auto pid = make("pid", {}, {set("kP", 0.8), set("kI", 1.7), set("kD", 0.12)});
  const StateSpace& r = pid->realization();
  ASSERT_EQ(r.num_states(), 1);
  EXPECT_EQ(r.a()(0, 0), 1.0);
  EXPECT_EQ(r.b()(0, 0), kTs * 1.7);
  EXPECT_EQ(r.b()(0, 1), 0.0);
  EXPECT_EQ(r.b()(0, 2), kTs * 10.0);
  EXPECT_EQ(r.c()(0, 0), 1.0);
  EXPECT_EQ(r.d()(0, 0), 0.8);
  EXPECT_EQ(r.d()(0, 1), 0.12);
  EXPECT_EQ(r.d()(0, 2), 0.0);
  EXPECT_TRUE(pid->option_values().empty());
}

TEST(Pid, ErrorsFormWithFilterIsTheDiscretisedLowPassOnTheRateError) {
  const double kp = 0.8, ki = 1.7, kd = 0.12, tf = 0.01;
  for (const std::string method : {"forward_euler", "backward_euler", "tustin"}) {
    const double alpha_d = integration_alpha(integration_method(method));
    for (const std::string imethod : {"forward_euler", "backward_euler", "tustin"}) {
      const double alpha_i = integration_alpha(integration_method(imethod));
      const auto pid = make("pid",
                            {{"derivative_filter", "Tf", ""}, {"derivative", method, ""},
                             {"integrator", imethod, ""}},
                            {set("kP", kp), set("kI", ki), set("kD", kd), set("Tf", tf)});
      for (Complex z : unit_circle_points()) {
        const auto g = response(*pid, z);
        const Complex f = integral(z, alpha_d);
        expect_near(g(0, 0), kp + ki * integral(z, alpha_i));
        expect_near(g(0, 1), kd * f / (tf + f));  // 1/(Tf s + 1), s -> 1/F
        expect_near(g(0, 2), 10.0 * kTs / (z - 1.0));
      }
    }
  }
}

TEST(Pid, TwoDofFormIsSystunesPid2WithSetPointWeights) {
  const double kp = 0.6, ki = 2.1, kd = 0.05, b = 0.7, c = 0.4, n = 60.0;
  for (const std::string method : {"forward_euler", "backward_euler", "tustin"}) {
    const double alpha = integration_alpha(integration_method(method));
    const auto pid = make("pid",
                          {{"form", "two_dof", ""}, {"derivative_filter", "N", ""},
                           {"derivative", method, ""}, {"integrator", method, ""}},
                          {set("kP", kp), set("kI", ki), set("kD", kd), set("N", n), set("b", b),
                           set("c", c)});
    ASSERT_EQ(pid->inputs()[0].name, "r");
    ASSERT_EQ(pid->inputs()[1].name, "y");
    for (Complex z : unit_circle_points()) {
      const auto g = response(*pid, z);
      const Complex f = integral(z, alpha);
      const Complex d = 1.0 / (1.0 / n + f);  // s/(Tf s + 1), s -> 1/F
      expect_near(g(0, 0), kp * b + ki * f + kd * c * d);
      expect_near(g(0, 1), -(kp + ki * f + kd * d));
    }
  }
}

TEST(Pid, DerivativeOnTheMeasurementHasNoKickAndNoFilterIsTheBackwardDifference) {
  const double kp = 0.6, ki = 2.1, kd = 0.05;
  const auto pid = make("pid", {{"form", "two_dof", ""}, {"derivative_on", "measurement", ""}},
                        {set("kP", kp), set("kI", ki), set("kD", kd)});
  EXPECT_EQ(pid->num_parameters(), 5);  // kP kI kD kaw b: no c
  for (Complex z : unit_circle_points()) {
    const auto g = response(*pid, z);
    expect_near(g(0, 0), kp + ki * kTs / (z - 1.0));
    expect_near(g(0, 1), -(kp + ki * kTs / (z - 1.0) + kd * (z - 1.0) / (kTs * z)));
  }
  // A unit step in r: u[0] is kP, with no kD/Ts kick.
  EXPECT_DOUBLE_EQ(pid->realization().d()(0, 0), kp);
}

TEST(Pid, RejectsOptionsThatDoNotApplyOrAnUnstableFilter) {
  EXPECT_TRUE(message_has([] { make("pid", {{"derivative_on", "measurement", ""}}); },
                          "applies to form two_dof only"));
  EXPECT_TRUE(message_has([] { make("pid", {{"derivativ", "tustin", "spec.yaml:7: x"}}); },
                          "spec.yaml:7: x: block 'b' (pid): option 'derivativ' is not known (did "
                          "you mean 'derivative'?)"));
  EXPECT_TRUE(message_has([] { make("pid", {{"form", "twodof", ""}}); }, "did you mean 'two_dof'"));
  EXPECT_TRUE(message_has([] { make("pid", {{"derivative", "tustin", ""}}); }, "nothing to discretise"));
  // Forward Euler needs Tf > Ts/2 for a stable filter.
  EXPECT_TRUE(message_has(
      [] {
        make("pid", {{"derivative_filter", "Tf", ""}, {"derivative", "forward_euler", ""}},
             {set("Tf", 0.4 * kTs)});
      },
      "Tf > Ts/2"));
  EXPECT_TRUE(message_has([] { make("pid", {{"form", "two_dof", ""}, {"derivative", "tustin", ""}}); },
                          "inside the unit circle"));
}

// Tustin with pre-warp at w: s = k (z - 1)/(z + 1), k = w/tan(w Ts/2).
Complex tustin_s(Complex z, double w) { return w / std::tan(0.5 * w * kTs) * (z - 1.0) / (z + 1.0); }

TEST(Filters, LeadLagIsTustinPrewarpedAtTheGeometricMean) {
  const double k = 1.5, fz = 3.0, fp = 25.0, wz = kTwoPi * fz, wp = kTwoPi * fp;
  const double w0 = std::sqrt(wz * wp);
  const auto block = make("lead_lag", {}, {set("k", k), set("fz", fz), set("fp", fp)});
  const auto c = [&](Complex s) { return k * (s / wz + 1.0) / (s / wp + 1.0); };
  for (Complex z : unit_circle_points()) expect_near(response(*block, z)(0, 0), c(tustin_s(z, w0)));
  // At the pre-warp frequency the discrete response is the continuous one.
  expect_near(response(*block, std::exp(kJ * w0 * kTs))(0, 0), c(kJ * w0));
  // ZOH: one pole at e^{-wp Ts}, DC gain k.
  const auto zoh = make("lead_lag", {{"discretization", "zoh", ""}},
                        {set("k", k), set("fz", fz), set("fp", fp)});
  const double p = std::exp(-wp * kTs);
  for (Complex z : unit_circle_points()) {
    // k (wp/wz)[1 + (wz - wp) (1 - p)/(wp (z - p))]
    expect_near(response(*zoh, z)(0, 0), k * wp / wz * (1.0 + (wz - wp) * (1.0 - p) / (wp * (z - p))));
  }
}

TEST(Filters, LowPassFirstOrderZohAndSecondOrderTustin) {
  const double fc = 30.0, wc = kTwoPi * fc;
  const auto first = make("low_pass", {{"order", "1", ""}, {"discretization", "zoh", ""}}, {set("fc", fc)});
  const double p = std::exp(-wc * kTs);
  for (Complex z : unit_circle_points()) expect_near(response(*first, z)(0, 0), (1.0 - p) / (z - p));
  const double zeta = 0.5;
  const auto second = make("low_pass", {}, {set("fc", fc), set("zeta", zeta)});
  for (Complex z : unit_circle_points()) {
    const Complex s = tustin_s(z, wc);
    expect_near(response(*second, z)(0, 0), wc * wc / (s * s + 2.0 * zeta * wc * s + wc * wc));
  }
  // At fc the gain is exactly 1/(2 zeta).
  EXPECT_NEAR(std::abs(response(*second, std::exp(kJ * wc * kTs))(0, 0)), 1.0 / (2.0 * zeta), 1e-12);
}

TEST(Filters, NotchByCentreWidthAndDepthHasItsDepthAtTheCentre) {
  const double fc = 45.0, width = 12.0, depth = -26.0, w0 = kTwoPi * fc;
  const auto notch = make("notch", {{"form", "centre_width_depth", ""}},
                          {set("fc", fc), set("width", width), set("depth", depth)});
  const double zp = width / (2.0 * fc), zz = zp * std::pow(10.0, depth / 20.0);
  for (Complex z : unit_circle_points()) {
    const Complex s = tustin_s(z, w0);
    expect_near(response(*notch, z)(0, 0),
                (s * s + 2.0 * zz * w0 * s + w0 * w0) / (s * s + 2.0 * zp * w0 * s + w0 * w0));
  }
  EXPECT_NEAR(20.0 * std::log10(std::abs(response(*notch, std::exp(kJ * w0 * kTs))(0, 0))), depth, 1e-10);
  EXPECT_NEAR(std::abs(response(*notch, 1.0)(0, 0)), 1.0, 1e-13);
  EXPECT_TRUE(message_has([] { make("notch", {{"form", "centre_width_depth", ""}}, {set("depth", 3.0)}); },
                          "depth < 0"));
}

TEST(Mimo, MatrixGainIsItsMatrixWithVectorPorts) {
  const auto k = make("matrix_gain", {{"outputs", "2", ""}, {"inputs", "3", ""}},
                      {set("K1_1", 1.0), set("K1_3", -2.0), set("K2_2", 0.5)});
  ASSERT_EQ(channel_names(k->inputs()), (std::vector<std::string>{"in1", "in2", "in3"}));
  ASSERT_EQ(channel_names(k->outputs()), (std::vector<std::string>{"out1", "out2"}));
  Eigen::MatrixXd want(2, 3);
  want << 1.0, 0.0, -2.0, 0.0, 0.5, 0.0;
  EXPECT_EQ(response(*k, std::exp(kJ * 0.3)).real(), want);
  EXPECT_EQ(k->num_states(), 0);
  EXPECT_TRUE(message_has([] { make("matrix_gain", {{"outputs", "0", ""}}); }, "integer in [1, 64]"));
}

TEST(Mimo, TunableTfIsItsRationalFunction) {
  // (0.2 z^2 - 0.1 z + 0.05)/(z^3 - 0.4 z^2 + 0.1 z - 0.02)
  const auto tf = make("tunable_tf", {{"numerator", "2", ""}, {"denominator", "3", ""}},
                       {set("den1", -0.4), set("den2", 0.1), set("den3", -0.02), set("num0", 0.2),
                        set("num1", -0.1), set("num2", 0.05)});
  for (Complex z : unit_circle_points()) {
    expect_near(response(*tf, z)(0, 0),
                (0.2 * z * z - 0.1 * z + 0.05) / (z * z * z - 0.4 * z * z + 0.1 * z - 0.02));
  }
  // The default start is 0.5^n/(z - 0.5)^n.
  const auto start = make("tunable_tf", {{"numerator", "0", ""}, {"denominator", "2", ""}});
  for (Complex z : unit_circle_points()) expect_near(response(*start, z)(0, 0), 0.25 / ((z - 0.5) * (z - 0.5)));
}

TEST(Mimo, TunableSsIsCXBPlusDAndTridiagonalHasThreeBands) {
  const auto ss = make("tunable_ss", {{"order", "3", ""}, {"inputs", "2", ""}, {"outputs", "2", ""}},
                       {set("A1_2", 0.2), set("A3_1", -0.1), set("C1_1", 1.0), set("C2_3", 2.0),
                        set("D2_1", 0.3)});
  const StateSpace& r = ss->realization();
  for (Complex z : unit_circle_points()) {
    const Eigen::MatrixXcd x = (z * Eigen::MatrixXcd::Identity(3, 3) - r.a().cast<Complex>()).inverse();
    const Eigen::MatrixXcd want = r.c().cast<Complex>() * x * r.b().cast<Complex>() + r.d().cast<Complex>();
    EXPECT_LE((response(*ss, z) - want).norm(), 1e-12 * want.norm());
  }
  EXPECT_EQ(r.a()(0, 1), 0.2);
  EXPECT_EQ(r.a()(2, 0), -0.1);
  EXPECT_EQ(r.a()(1, 1), 0.5);
  EXPECT_EQ(ss->num_parameters(), 9 + 6 + 6 + 4);
  const auto tri = make("tunable_ss", {{"order", "4", ""}, {"structure", "tridiagonal", ""},
                                       {"feedthrough", "false", ""}});
  EXPECT_EQ(tri->num_parameters(), (3 * 4 - 2) + 4 + 4);
  EXPECT_FALSE(tri->has_feedthrough());
  // A1_3 exists in the full form only.
  EXPECT_TRUE(message_has(
      [] { make("tunable_ss", {{"order", "4", ""}, {"structure", "tridiagonal", ""}}, {set("A1_3", 1.0)}); },
      "unknown parameter 'A1_3'"));
}

}  // namespace
}  // namespace aerotune
