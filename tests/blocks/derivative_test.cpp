// Derivatives of every block's realisation and frequency response with
// respect to every parameter, against central finite differences at random
// parameter points. The table below must cover every registered block type,
// so a new type cannot skip this test.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <map>
#include <optional>
#include <stdexcept>
#include <random>

#include "aerotune/blocks/factory.hpp"

namespace aerotune {
namespace {

using Complex = std::complex<double>;
constexpr double kTs = 0.01;

struct Range {
  double lo, hi;
};

// One block form: a type, its options, the ranges random points are drawn
// from (valid, away from the limits) by parameter name, and the range of
// every parameter not named (the entries of the matrix blocks).
struct Variant {
  std::string label;
  std::string type;
  std::vector<BlockOption> options;
  std::map<std::string, Range> ranges;
  std::optional<Range> other;
};

BlockOption option(const std::string& name, const std::string& value) { return {name, value, ""}; }

const std::map<std::string, Range> kPidGains = {
    {"kP", {-2.0, 2.0}}, {"kI", {-3.0, 3.0}}, {"kD", {-0.5, 0.5}}, {"kaw", {1.0, 50.0}},
    {"b", {0.2, 1.2}},   {"c", {0.0, 1.0}},   {"Tf", {0.012, 0.05}}, {"N", {20.0, 80.0}}};

// Every registered type has at least one variant (TableCoversEveryType).
const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = {
      {"gain", "gain", {}, {{"k", {-3.0, 3.0}}}, {}},
      {"sum", "sum", {}, {}, {}},
      {"integrator", "integrator", {}, {}, {}},
      {"delay", "delay", {}, {}, {}},
      {"pid", "pid", {}, kPidGains, {}},
      {"pid_errors_Tf", "pid", {option("derivative_filter", "Tf")}, kPidGains, {}},
      {"pid_errors_N_tustin", "pid",
       {option("derivative_filter", "N"), option("integrator", "tustin"),
        option("derivative", "tustin")},
       kPidGains, {}},
      {"pid_errors_Tf_forward", "pid",
       {option("derivative_filter", "Tf"), option("derivative", "forward_euler"),
        option("integrator", "backward_euler")},
       kPidGains, {}},
      {"pid_two_dof", "pid", {option("form", "two_dof")}, kPidGains, {}},
      {"pid_two_dof_Tf_measurement", "pid",
       {option("form", "two_dof"), option("derivative_filter", "Tf"),
        option("derivative_on", "measurement"), option("derivative", "forward_euler")},
       kPidGains, {}},
      {"pid_two_dof_N_tustin", "pid",
       {option("form", "two_dof"), option("derivative_filter", "N"),
        option("integrator", "backward_euler"), option("derivative", "tustin")},
       kPidGains, {}},
      {"pi", "pi", {}, {{"kP", {-2.0, 2.0}}, {"kI", {-3.0, 3.0}}, {"kaw", {1.0, 50.0}}}, {}},
      {"feedforward", "feedforward", {}, {{"a", {-0.9, 0.99}}, {"b", {-0.9, 0.95}}, {"c", {-3.0, 3.0}}}, {}},
      {"command_filter", "command_filter", {}, {{"wn", {0.3, 8.0}}, {"zeta", {0.3, 1.5}}}, {}},
      {"notch", "notch", {},
       {{"wz", {3.0, 60.0}}, {"zz", {0.05, 0.9}}, {"wp", {10.0, 80.0}}, {"zp", {0.3, 1.5}}}, {}},
      {"notch_centre", "notch", {option("form", "centre_width_depth")},
       {{"fc", {2.0, 30.0}}, {"width", {1.0, 10.0}}, {"depth", {-40.0, -3.0}}}, {}},
      {"lag", "lag", {}, {{"tau", {0.005, 0.5}}}, {}},
      {"lead_lag", "lead_lag", {}, {{"k", {0.2, 3.0}}, {"fz", {0.5, 10.0}}, {"fp", {2.0, 40.0}}}, {}},
      {"lead_lag_zoh", "lead_lag", {option("discretization", "zoh")},
       {{"k", {0.2, 3.0}}, {"fz", {0.5, 10.0}}, {"fp", {2.0, 40.0}}}, {}},
      {"low_pass", "low_pass", {}, {{"fc", {2.0, 40.0}}, {"zeta", {0.3, 1.2}}}, {}},
      {"low_pass_1_zoh", "low_pass", {option("order", "1"), option("discretization", "zoh")},
       {{"fc", {2.0, 40.0}}}, {}},
      {"matrix_gain", "matrix_gain", {option("outputs", "2"), option("inputs", "3")}, {},
       Range{-2.0, 2.0}},
      {"tunable_tf", "tunable_tf", {option("numerator", "2"), option("denominator", "3")}, {},
       Range{-0.1, 0.1}},
      {"tunable_tf_proper", "tunable_tf", {option("numerator", "3"), option("denominator", "3")},
       {}, Range{-0.1, 0.1}},
      {"tunable_ss", "tunable_ss", {option("order", "3"), option("inputs", "2"), option("outputs", "2")},
       {}, Range{-0.3, 0.3}},
      {"tunable_ss_tridiagonal", "tunable_ss",
       {option("order", "4"), option("structure", "tridiagonal"), option("feedthrough", "false")},
       {}, Range{-0.25, 0.25}},
      {"saturation", "saturation", {}, {{"lower", {-2.0, -0.5}}, {"upper", {0.5, 2.0}}}, {}},
      {"plant", "plant", {}, {}, {}},
  };
  return v;
}

const Variant& variant(const std::string& label) {
  for (const auto& v : variants()) {
    if (v.label == label) return v;
  }
  throw std::runtime_error("no variant " + label);
}

Range range_of(const Variant& v, const std::string& parameter) {
  const auto it = v.ranges.find(parameter);
  if (it != v.ranges.end()) return it->second;
  if (v.other) return *v.other;
  throw std::runtime_error("no range for " + v.label + "." + parameter);
}

BlockSpec spec_for(const std::string& type, std::vector<BlockOption> options = {}) {
  BlockSpec spec;
  spec.type = type;
  spec.name = "b";
  spec.sample_time = kTs;
  spec.options = std::move(options);
  if (type == "sum") spec.signs = {1.0, -1.0};
  if (type == "plant") {
    Eigen::MatrixXd a(2, 2), b(2, 1), c(1, 2);
    a << -1.0, 2.0, -3.0, -0.5;
    b << 0.0, 1.0;
    c << 1.0, 0.5;
    spec.model = StateSpace(a, b, c, Eigen::MatrixXd::Zero(1, 1));
  }
  return spec;
}

double norm(const Eigen::MatrixXd& m) { return m.norm(); }
double norm(const Eigen::MatrixXcd& m) { return m.norm(); }

// |fd - analytic| <= 1e-6 |analytic| + a floor far below that for the
// exact-zero derivatives, where the difference is pure rounding.
template <typename M>
void expect_matches(const M& fd, const M& analytic, double value_norm, const std::string& what) {
  ASSERT_EQ(fd.rows(), analytic.rows()) << what;
  ASSERT_EQ(fd.cols(), analytic.cols()) << what;
  const double err = norm(M(fd - analytic));
  EXPECT_LE(err, 1e-6 * norm(analytic) + 1e-11 * (1.0 + value_norm))
      << what << ": finite difference\n" << fd << "\nanalytic\n" << analytic;
}

class BlockDerivatives : public ::testing::TestWithParam<std::string> {};

TEST_P(BlockDerivatives, MatchCentralFiniteDifferences) {
  const Variant& v = variant(GetParam());
  const std::string type = v.label;
  auto block = make_block(spec_for(v.type, v.options));
  for (const auto& p : block->parameters()) ASSERT_NO_THROW(range_of(v, p.name)) << p.name;

  std::mt19937_64 rng(12345);
  const std::vector<Complex> points = {std::polar(1.0, 0.004), std::polar(1.0, 0.05),
                                       std::polar(1.0, 0.4), std::polar(1.0, 1.9),
                                       std::polar(1.0, 3.1)};
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd x(block->num_parameters());
    for (int i = 0; i < block->num_parameters(); ++i) {
      const Range r = range_of(v, block->parameters()[i].name);
      x[i] = std::uniform_real_distribution<double>(r.lo, r.hi)(rng);
    }
    block->set_parameters(x);
    for (int i = 0; i < block->num_parameters(); ++i) {
      const std::string name = type + "." + block->parameters()[i].name;
      const Range r = range_of(v, block->parameters()[i].name);
      const double h = 1e-5 * std::max(std::abs(x[i]), 0.1 * (r.hi - r.lo));
      const auto plus = block->clone();
      const auto minus = block->clone();
      plus->set_parameter(i, x[i] + h);
      minus->set_parameter(i, x[i] - h);
      const StateSpace& rp = plus->realization();
      const StateSpace& rm = minus->realization();
      const RealizationDerivative& d = block->realization_derivative(i);
      const StateSpace& r0 = block->realization();
      expect_matches<Eigen::MatrixXd>((rp.a() - rm.a()) / (2 * h), d.da, r0.a().norm(), name + " dA");
      expect_matches<Eigen::MatrixXd>((rp.b() - rm.b()) / (2 * h), d.db, r0.b().norm(), name + " dB");
      expect_matches<Eigen::MatrixXd>((rp.c() - rm.c()) / (2 * h), d.dc, r0.c().norm(), name + " dC");
      expect_matches<Eigen::MatrixXd>((rp.d() - rm.d()) / (2 * h), d.dd, r0.d().norm(), name + " dD");

      Eigen::MatrixXcd gp, gm, g0, dg;
      for (Complex z : points) {
        plus->frequency_response(z, gp);
        minus->frequency_response(z, gm);
        block->frequency_response(z, g0);
        block->frequency_response_derivative(z, i, dg);
        expect_matches<Eigen::MatrixXcd>((gp - gm) / (2 * h), dg, g0.norm(),
                                         name + " dG at z = " + std::to_string(std::arg(z)));
      }
    }
  }
}

std::vector<std::string> variant_labels() {
  std::vector<std::string> labels;
  for (const auto& v : variants()) labels.push_back(v.label);
  return labels;
}

INSTANTIATE_TEST_SUITE_P(AllTypes, BlockDerivatives, ::testing::ValuesIn(variant_labels()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

TEST(BlockDerivatives, TableCoversEveryType) {
  for (const auto& type : block_type_names()) {
    bool covered = false;
    for (const auto& v : variants()) covered = covered || v.type == type;
    EXPECT_TRUE(covered) << type;
  }
}

// The derivative path caches (zI - A)^-1 per point; interleaving points and
// parameters must give the same numbers as fresh evaluations.
TEST(BlockDerivatives, CacheDoesNotLeakBetweenPoints) {
  auto block = make_block(spec_for("notch"));
  const auto fresh = block->clone();
  Eigen::MatrixXcd a, b;
  const Complex z1 = std::polar(1.0, 0.3), z2 = std::polar(1.0, 1.1);
  block->frequency_response(z1, a);
  block->frequency_response_derivative(z2, 0, a);
  block->frequency_response_derivative(z2, 2, a);
  fresh->frequency_response_derivative(z2, 2, b);
  EXPECT_EQ(a, b);
  block->frequency_response(z1, a);
  fresh->frequency_response(z1, b);
  EXPECT_EQ(a, b);
  block->set_parameter(2, 41.0);  // the cache must not survive a parameter change
  fresh->set_parameter(2, 41.0);
  block->frequency_response(z1, a);
  const auto third = fresh->clone();
  third->frequency_response(z1, b);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace aerotune
