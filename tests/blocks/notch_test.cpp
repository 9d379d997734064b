// Notch: pre-warp makes the discrete response at the notch frequency equal the
// continuous one; unity DC gain; the Tustin and ZOH helpers agree with
// lti/discretize (two code paths, same realisation convention).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "aerotune/core/error.hpp"
#include "aerotune/blocks/lag.hpp"
#include "aerotune/blocks/notch.hpp"
#include "aerotune/lti/discretize.hpp"
#include "blocks/discretization_derivatives.hpp"

namespace aerotune {
namespace {

using Complex = std::complex<double>;
constexpr double kTs = 0.01;
const Complex kJ(0.0, 1.0);

Complex continuous_notch(Complex s, double wz, double zz, double wp, double zp) {
  return (wp * wp / (wz * wz)) * (s * s + 2.0 * zz * wz * s + wz * wz) /
         (s * s + 2.0 * zp * wp * s + wp * wp);
}

NotchBlock make_notch(double wz, double zz, double wp, double zp) {
  NotchBlock block("notch", kTs);
  Eigen::VectorXd v(4);
  v << wz, zz, wp, zp;
  block.set_parameters(v);
  return block;
}

TEST(Notch, PrewarpMatchesContinuousAtTheNotchFrequency) {
  struct Case {
    double wz, zz, wp, zp;
  };
  // The reference roll and pitch notches (double real pole at -30 rad/s),
  // plus a pole pair and a notch near Nyquist where pre-warping matters most.
  for (const Case& c : {Case{11.880, 0.2241, 30.0, 1.0}, Case{8.366, 0.2032, 30.0, 1.0},
                        Case{20.0, 0.05, 45.0, 0.6}, Case{250.0, 0.1, 200.0, 0.8}}) {
    const NotchBlock block = make_notch(c.wz, c.zz, c.wp, c.zp);
    Eigen::MatrixXcd g;
    block.frequency_response(std::exp(kJ * c.wz * kTs), g);
    const Complex expected = continuous_notch(kJ * c.wz, c.wz, c.zz, c.wp, c.zp);
    EXPECT_LE(std::abs(g(0, 0) - expected), 1e-12 * std::abs(expected))
        << "wz = " << c.wz << ": " << g(0, 0) << " vs " << expected;
    // Without pre-warp the discrete notch would sit elsewhere: the response at
    // wz differs from the continuous one by far more than rounding (so the
    // check above can fail).
    const double k = 2.0 / kTs;
    const Complex z = std::exp(kJ * c.wz * kTs);
    const Complex unwarped = continuous_notch(k * (z - 1.0) / (z + 1.0), c.wz, c.zz, c.wp, c.zp);
    EXPECT_GT(std::abs(unwarped - expected), 1e-6 * std::abs(expected));
    block.frequency_response(Complex(1.0, 0.0), g);
    EXPECT_NEAR(std::abs(g(0, 0) - 1.0), 0.0, 1e-13) << "DC gain";
  }
}

TEST(Notch, ReferenceNotchDepth) {
  // |N(j wz)| = (wp^2/wz^2) 2 zz wz^2 / (wp^2 + wz^2) for the double real pole.
  const double wz = 11.880, zz = 0.2241, wp = 30.0;
  const NotchBlock block = make_notch(wz, zz, wp, 1.0);
  Eigen::MatrixXcd g;
  block.frequency_response(std::exp(kJ * wz * kTs), g);
  EXPECT_NEAR(std::abs(g(0, 0)), wp * wp / (wz * wz) * 2.0 * zz * wz * wz / (wp * wp + wz * wz),
              1e-12);
}

TEST(Notch, RejectsInvalidValuesAndStaysUnchanged) {
  NotchBlock block = make_notch(11.88, 0.2241, 30.0, 1.0);
  const StateSpace before = block.realization();
  Eigen::MatrixXcd g0, g1;
  block.frequency_response(std::exp(kJ * 3.0 * kTs), g0);
  try {
    block.set_parameter(block.parameter_index("zz"), -0.1);
    FAIL() << "negative damping accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("zz >= 0"), std::string::npos) << e.what();
  }
  EXPECT_EQ(block.parameters()[1].value, 0.2241);
  EXPECT_EQ(block.realization().a(), before.a());
  EXPECT_EQ(block.realization().c(), before.c());
  EXPECT_EQ(block.realization().d(), before.d());
  block.frequency_response(std::exp(kJ * 3.0 * kTs), g1);
  EXPECT_EQ(g0, g1);
  // Above Nyquist the pre-warp is undefined.
  EXPECT_THROW(block.set_parameter(0, 400.0), InputError);
  EXPECT_THROW(block.set_parameter(3, 0.0), InputError);
  EXPECT_THROW(block.set_parameter(2, -30.0), InputError);
  // A vector with one bad entry changes nothing either.
  Eigen::VectorXd v(4);
  v << 5.0, 0.3, 30.0, -1.0;
  EXPECT_THROW(block.set_parameters(v), InputError);
  EXPECT_EQ(block.parameter_values(), (Eigen::VectorXd(4) << 11.88, 0.2241, 30.0, 1.0).finished());
  EXPECT_EQ(block.realization().b(), before.b());
}

TEST(DiscretizationHelpers, TustinAgreesWithLtiDiscretize) {
  const NotchBlock block = make_notch(9.0, 0.15, 35.0, 0.8);
  const StateSpace cont = block.continuous();
  const double wz = 9.0;
  const double k = blocks_detail::tustin_constant(wz, kTs, nullptr);
  const auto mine =
      blocks_detail::tustin_with_derivatives(cont.a(), cont.b(), cont.c(), cont.d(), k, {}, {});
  DiscretizationOptions options;
  options.method = DiscretizationMethod::kTustin;
  options.prewarp_rad_s = wz;
  const StateSpace lti = discretize(cont, kTs, options);
  EXPECT_LE((mine.a - lti.a()).norm(), 1e-13 * lti.a().norm());
  EXPECT_LE((mine.b - lti.b()).norm(), 1e-13 * lti.b().norm());
  EXPECT_LE((mine.c - lti.c()).norm(), 1e-13 * lti.c().norm());
  EXPECT_LE((mine.d - lti.d()).norm(), 1e-13 * lti.d().norm());
}

TEST(DiscretizationHelpers, TustinConstantDerivative) {
  double dk = 0.0;
  const double w = 37.0, h = 1e-5;
  blocks_detail::tustin_constant(w, kTs, &dk);
  const double fd = (blocks_detail::tustin_constant(w + h, kTs, nullptr) -
                     blocks_detail::tustin_constant(w - h, kTs, nullptr)) /
                    (2 * h);
  EXPECT_NEAR(dk, fd, 1e-7 * std::abs(fd));
  EXPECT_DOUBLE_EQ(blocks_detail::tustin_constant(0.0, kTs, nullptr), 2.0 / kTs);
}

TEST(DiscretizationHelpers, ZohDerivativeOfALagIsClosedForm) {
  // A = -1/tau, B = 1/tau: Ad = e^{-T/tau}, dAd/dtau = Ad T/tau^2 = -dBd/dtau.
  const double tau = 0.07;
  RealizationDerivative d;
  d.da = Eigen::MatrixXd::Constant(1, 1, 1.0 / (tau * tau));
  d.db = Eigen::MatrixXd::Constant(1, 1, -1.0 / (tau * tau));
  const auto r = blocks_detail::zoh_with_derivatives(
      Eigen::MatrixXd::Constant(1, 1, -1.0 / tau), Eigen::MatrixXd::Constant(1, 1, 1.0 / tau),
      Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1), kTs, {d});
  const double ad = std::exp(-kTs / tau);
  EXPECT_NEAR(r.a(0, 0), ad, 1e-15);
  EXPECT_NEAR(r.b(0, 0), 1.0 - ad, 1e-15);
  EXPECT_NEAR(r.derivatives[0].da(0, 0), ad * kTs / (tau * tau), 1e-13);
  EXPECT_NEAR(r.derivatives[0].db(0, 0), -ad * kTs / (tau * tau), 1e-13);
  // And the lag block (closed form) agrees with lti/discretize's ZOH.
  LagBlock lag("lag", kTs);
  lag.set_parameter(0, tau);
  EXPECT_NEAR(lag.realization().a()(0, 0), ad, 1e-15);
  EXPECT_NEAR(lag.realization_derivative(0).da(0, 0), r.derivatives[0].da(0, 0), 1e-13);
}

}  // namespace
}  // namespace aerotune
