// Parametric models: evaluation in written order (the bits of the same
// arithmetic done by hand), exact derivatives against central finite
// differences, and the sampling streams.
#include "aerotune/lti/parametric_state_space.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

ModelParameter parameter(const std::string& name, double value) {
  ModelParameter p;
  p.name = name;
  p.value = value;
  return p;
}

ExpressionFactor by(int parameter, bool divide = false) {
  ExpressionFactor f;
  f.parameter = parameter;
  f.divide = divide;
  return f;
}

// x' = [[k, a/tau], [-1/tau, a*b - 2*k/tau]] x + [[b/tau^2], [0]] u (tau twice,
// so the product rule and the quotient rule are both exercised), y = [a 1] x.
ParametricStateSpace test_model() {
  std::vector<ModelParameter> ps = {parameter("k", -0.7), parameter("a", 1.3),
                                    parameter("tau", 0.25), parameter("b", 2.1)};
  StateSpace constant(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 1),
                      (Eigen::MatrixXd(1, 2) << 0.0, 1.0).finished(), Eigen::MatrixXd::Zero(1, 1));
  std::vector<MatrixEntry> entries;
  auto add = [&](ModelMatrix m, int r, int c, std::vector<ExpressionTerm> terms) {
    MatrixEntry e;
    e.matrix = m;
    e.row = r;
    e.col = c;
    e.expression.terms = std::move(terms);
    entries.push_back(e);
  };
  add(ModelMatrix::kA, 0, 0, {{1.0, {by(0)}}});
  add(ModelMatrix::kA, 0, 1, {{1.0, {by(1), by(2, true)}}});
  add(ModelMatrix::kA, 1, 0, {{-1.0, {by(2, true)}}});
  add(ModelMatrix::kA, 1, 1, {{1.0, {by(1), by(3)}}, {-2.0, {by(0), by(2, true)}}});
  add(ModelMatrix::kB, 0, 0, {{1.0, {by(3), by(2, true), by(2, true)}}});
  add(ModelMatrix::kC, 0, 0, {{1.0, {by(1)}}});
  return ParametricStateSpace(std::move(ps), constant, std::move(entries));
}

TEST(ParametricStateSpace, EvaluatesInWrittenOrder) {
  const ParametricStateSpace m = test_model();
  const StateSpace& s = m.nominal();
  const double k = -0.7, a = 1.3, tau = 0.25, b = 2.1;
  EXPECT_EQ(s.a()(0, 0), k);
  EXPECT_EQ(s.a()(0, 1), a / tau);
  EXPECT_EQ(s.a()(1, 0), -1.0 / tau);
  EXPECT_EQ(s.a()(1, 1), a * b + -2.0 * k / tau);
  EXPECT_EQ(s.b()(0, 0), b / tau / tau);
  EXPECT_EQ(s.c()(0, 0), a);
  EXPECT_EQ(s.c()(0, 1), 1.0);  // the constant part
  EXPECT_EQ(m.entries_of(2).size(), 4u);
  EXPECT_EQ(m.entries_of(3).size(), 2u);
}

TEST(ParametricStateSpace, DerivativesMatchCentralDifferences) {
  const ParametricStateSpace m = test_model();
  const Eigen::VectorXd x = m.values();
  for (int k = 0; k < m.num_parameters(); ++k) {
    SCOPED_TRACE(m.parameters()[k].name);
    const StateSpaceDerivative d = m.derivative(x, k);
    const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
    Eigen::VectorXd up = x, down = x;
    up[k] += h;
    down[k] -= h;
    const StateSpace su = m.evaluate(up), sd = m.evaluate(down);
    const auto check = [&](const Eigen::MatrixXd& exact, const Eigen::MatrixXd& hi,
                           const Eigen::MatrixXd& lo) {
      const Eigen::MatrixXd fd = (hi - lo) / (2.0 * h);
      ASSERT_EQ(exact.rows(), fd.rows());
      ASSERT_EQ(exact.cols(), fd.cols());
      for (int i = 0; i < fd.rows(); ++i) {
        for (int j = 0; j < fd.cols(); ++j) {
          EXPECT_NEAR(exact(i, j), fd(i, j), 1e-6 * std::max(1.0, std::abs(fd(i, j))))
              << i << "," << j;
        }
      }
    };
    check(d.da, su.a(), sd.a());
    check(d.db, su.b(), sd.b());
    check(d.dc, su.c(), sd.c());
    check(d.dd, su.d(), sd.d());
  }
}

TEST(ParametricStateSpace, ExactDerivativeOfAQuotient) {
  const ParametricStateSpace m = test_model();
  const StateSpaceDerivative d = m.derivative(m.values(), 2);
  const double a = 1.3, tau = 0.25, b = 2.1, k = -0.7;
  EXPECT_DOUBLE_EQ(d.da(0, 1), -a / (tau * tau));
  EXPECT_DOUBLE_EQ(d.da(1, 0), 1.0 / (tau * tau));
  EXPECT_DOUBLE_EQ(d.da(1, 1), 2.0 * k / (tau * tau));
  EXPECT_DOUBLE_EQ(d.db(0, 0), -2.0 * b / (tau * tau * tau));
}

TEST(ParametricStateSpace, NonFiniteEntryIsAnInputError) {
  const ParametricStateSpace m = test_model();
  Eigen::VectorXd x = m.values();
  x[2] = 0.0;
  EXPECT_THROW(m.evaluate(x), InputError);
  EXPECT_THROW(m.parameter_index("tua"), InputError);
}

TEST(ParametricStateSpace, ExpressionText) {
  const ParametricStateSpace m = test_model();
  const auto names = m.parameter_names();
  EXPECT_EQ(m.entries()[1].expression.text(names), "a/tau");
  EXPECT_EQ(m.entries()[2].expression.text(names), "-1/tau");
  EXPECT_EQ(m.entries()[3].expression.text(names), "a*b - 2*k/tau");
}

TEST(ModelParameter, SamplesAreReproducibleAndInsideTheirUncertainty) {
  std::vector<ModelParameter> ps = {parameter("fixed", 3.0), parameter("r", 1.0),
                                    parameter("n", 5.0)};
  ps[1].uncertainty.kind = UncertaintyKind::kRange;
  ps[1].uncertainty.lower = 0.5;
  ps[1].uncertainty.upper = 2.0;
  ps[2].uncertainty.kind = UncertaintyKind::kNormal;
  ps[2].uncertainty.sd = 0.5;
  ps[2].lower = 4.5;  // a truncation that bites
  EXPECT_EQ(uncertain_parameter_indices(ps), (std::vector<int>{1, 2}));
  double sum_r = 0.0, sum_n = 0.0;
  std::set<double> distinct;
  const int count = 20000;
  for (int k = 0; k < count; ++k) {
    const Eigen::VectorXd v = sample_parameter_values(ps, 7, k);
    EXPECT_EQ(v[0], 3.0);
    ASSERT_GE(v[1], 0.5);
    ASSERT_LT(v[1], 2.0);
    ASSERT_GE(v[2], 4.5);
    sum_r += v[1];
    sum_n += v[2];
    distinct.insert(v[1]);
    if (k < 50) {
      EXPECT_EQ(v, sample_parameter_values(ps, 7, k));  // stream k alone
    }
  }
  EXPECT_EQ(distinct.size(), static_cast<std::size_t>(count));
  EXPECT_NEAR(sum_r / count, 1.25, 0.01);  // uniform mean, sd 0.43 / sqrt(n) = 0.003
  // Mean of a normal (5, 0.5) truncated below at 4.5 (alpha = -1):
  // 5 + 0.5 phi(-1) / (1 - Phi(-1)) = 5 + 0.5 * 0.24197 / 0.84134 = 5.14380.
  EXPECT_NEAR(sum_n / count, 5.14380, 0.01);
  EXPECT_NE(sample_parameter_values(ps, 8, 0), sample_parameter_values(ps, 7, 0));
}

}  // namespace
}  // namespace aerotune
