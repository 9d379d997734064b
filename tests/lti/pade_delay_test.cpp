// Padé input delays: the realisation against the closed-form approximants,
// its phase against the pure delay, and a delayed parametric model against
// the model times the approximant, with its derivative by the delay.
#include "aerotune/lti/pade_delay.hpp"

#include <gtest/gtest.h>

#include <complex>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"

namespace aerotune {
namespace {

using cd = std::complex<double>;

cd response(const StateSpace& s, double w, int out = 0, int in = 0) {
  return FrequencyResponseEvaluator(s, FrequencyResponseEvaluator::Method::kHessenberg).at_rad_s(w)(out, in);
}

TEST(PadeDelay, IsTheClosedFormApproximantOfOrdersOneAndTwo) {
  for (double w : {0.1, 1.0, 3.0, 20.0}) {
    const cd x(0.0, w);
    const cd first = (1.0 - x / 2.0) / (1.0 + x / 2.0);
    const cd second = (1.0 - x / 2.0 + x * x / 12.0) / (1.0 + x / 2.0 + x * x / 12.0);
    EXPECT_LT(std::abs(response(pade_delay(1), w) - first), 1e-14) << w;
    EXPECT_LT(std::abs(response(pade_delay(2), w) - second), 1e-14) << w;
  }
}

TEST(PadeDelay, IsAnAllPassWhosePhaseIsTheDelayAtLowFrequency) {
  for (int n = 1; n <= 8; ++n) {
    const StateSpace p = pade_delay(n);
    EXPECT_EQ(p.num_states(), n);
    for (double w : {0.05, 0.5, 2.0}) {
      const cd h = response(p, w);
      EXPECT_NEAR(std::abs(h), 1.0, 1e-12) << n << " " << w;
      // The [n/n] approximant's phase error grows as w^(2n+1).
      if (w <= 0.5) {
        EXPECT_NEAR(std::arg(h), -w, 2.0 * std::pow(w, 2 * n + 1) / 12.0 + 1e-14) << n << " " << w;
      }
    }
  }
  EXPECT_THROW(pade_delay(0), InputError);
  EXPECT_THROW(pade_delay(9), InputError);
}

// x' = -x/T + K/T u, y = x, with the delay `tau` on u.
ParametricStateSpace lag() {
  std::vector<ModelParameter> ps(3);
  ps[0].name = "T";
  ps[0].value = 0.5;
  ps[1].name = "K";
  ps[1].value = 2.0;
  ps[2].name = "tau";
  ps[2].value = 0.08;
  MatrixEntry a{ModelMatrix::kA, 0, 0, {}};
  a.expression.terms.push_back({-1.0, {{0, 1.0, true}}});
  MatrixEntry b{ModelMatrix::kB, 0, 0, {}};
  b.expression.terms.push_back({1.0, {{1, 1.0, false}, {0, 1.0, true}}});
  MatrixEntry d{ModelMatrix::kD, 0, 0, {}};  // a feedthrough 0.5 K, so that D is delayed too
  d.expression.terms.push_back({0.5, {{1, 1.0, false}}});
  StateSpace constant(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1),
                      Eigen::MatrixXd::Zero(1, 1), 0.0, {{"x", ""}}, {{"u", ""}}, {{"y", ""}});
  return ParametricStateSpace(ps, constant, {a, b, d});
}

TEST(PadeInputDelays, AreTheModelTimesTheApproximantWithExactDerivatives) {
  const ParametricStateSpace model = lag();
  const ParametricStateSpace delayed = with_pade_input_delays(model, {{0, 2, 3}});
  EXPECT_EQ(delayed.nominal().num_states(), 4);
  EXPECT_EQ(delayed.nominal().states()[1].name, "u_delay1");
  const StateSpace pade = pade_delay(3);
  for (double w : {0.3, 2.0, 15.0}) {
    const cd expected = response(model.nominal(), w) * response(pade, w * 0.08);
    EXPECT_LT(std::abs(response(delayed.nominal(), w) - expected), 1e-12 * std::abs(expected)) << w;
  }
  // The delay stays a parameter: a new value moves the approximant.
  Eigen::VectorXd v = delayed.values();
  v[2] = 0.2;
  EXPECT_LT(std::abs(response(delayed.evaluate(v), 1.0) - response(model.nominal(), 1.0) * response(pade, 0.2)),
            1e-12);
  for (int k = 0; k < 3; ++k) {
    const StateSpaceDerivative d = delayed.derivative(v, k);
    const double h = 1e-6 * std::abs(v[k]);
    Eigen::VectorXd vp = v, vm = v;
    vp[k] += h;
    vm[k] -= h;
    const StateSpace p = delayed.evaluate(vp), m = delayed.evaluate(vm);
    EXPECT_LT((d.da - (p.a() - m.a()) / (2 * h)).norm(), 1e-6 * (d.da.norm() + 1)) << k;
    EXPECT_LT((d.db - (p.b() - m.b()) / (2 * h)).norm(), 1e-6 * (d.db.norm() + 1)) << k;
    EXPECT_LT((d.dc - (p.c() - m.c()) / (2 * h)).norm(), 1e-6 * (d.dc.norm() + 1)) << k;
    EXPECT_LT((d.dd - (p.d() - m.d()) / (2 * h)).norm(), 1e-6 * (d.dd.norm() + 1)) << k;
  }
  EXPECT_THROW(with_pade_input_delays(model, {{0, 2, 2}, {0, 2, 2}}), InputError);
  EXPECT_THROW(with_pade_input_delays(model, {{1, 2, 2}}), InputError);
}

}  // namespace
}  // namespace aerotune
