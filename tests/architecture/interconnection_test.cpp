// Interconnection: closed loops against closed forms, the time-domain and
// frequency-domain paths against each other, derivatives against finite
// differences, and diagram errors reported by name.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "architecture/frequency_derivative_check.hpp"
#include "architecture/test_helpers.hpp"
#include "support/diagram_builders.hpp"

namespace aerotune {
namespace {

using cd = std::complex<double>;
using testing::plant_block;

constexpr double kTs = 0.01;

StateSpace first_order_plant(double a) { return testing::first_order(a); }

using testing::block_instance;  // at Ts = 0.01 s, kTs

ParameterOverride value(const std::string& name, double v, bool tunable = true) {
  return testing::parameter(name, v, tunable);
}

Diagram unity_feedback(double k) { return testing::unity_feedback(k, kTs); }

Architecture unity_loop(double a, double k) {
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(plant_block(first_order_plant(a), kTs));
  return Architecture(unity_feedback(k), std::move(plants), {"first-order"});
}

TEST(Interconnection, UnityFeedbackMatchesClosedForm) {
  const double a = 3.0, k = 2.5;
  Architecture arch = unity_loop(a, k);
  // ZOH of a/(s+a): Gd(z) = (1 - e^{-a Ts}) / (z - e^{-a Ts}).
  const double p = std::exp(-a * kTs);
  const StateSpace t = arch.closed_loop(0, {"r", "u"}, {"y", "u"});
  FrequencyResponseEvaluator eval(t);
  for (double w : {0.1, 1.0, 10.0, 100.0, 300.0}) {
    const cd z = std::polar(1.0, w * kTs);
    const cd gd = (1.0 - p) / (z - p);
    const Eigen::MatrixXcd h = eval.at_rad_s(w);
    EXPECT_NEAR(std::abs(h(0, 0) - k * gd / (1.0 + k * gd)), 0.0, 1e-12) << w;  // T
    EXPECT_NEAR(std::abs(h(1, 1) - 1.0 / (1.0 + k * gd)), 0.0, 1e-12) << w;     // S at u
  }
  // Closed-loop pole: z = p - k (1 - p).
  ASSERT_EQ(t.num_states(), 1);
  EXPECT_NEAR(t.a()(0, 0), p - k * (1.0 - p), 1e-14);
}

TEST(Interconnection, FrequencyEvaluatorMatchesClosedForm) {
  const double a = 3.0, k = 2.5;
  Architecture arch = unity_loop(a, k);
  const double p = std::exp(-a * kTs);
  std::vector<double> grid = {0.1, 1.0, 10.0, 100.0, 300.0};
  ClosedLoopFrequencyResponse fr(arch, {"u"}, {"u", "y"}, grid);
  std::vector<Eigen::MatrixXcd> out;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    fr.evaluate(static_cast<int>(i), out);
    const cd gd = (1.0 - p) / (std::polar(1.0, grid[i] * kTs) - p);
    EXPECT_NEAR(std::abs(out[0](0, 0) - 1.0 / (1.0 + k * gd)), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(out[0](1, 0) - gd / (1.0 + k * gd)), 0.0, 1e-12);  // PS
  }
}

// The two paths of the reference architecture: closed-loop state space then
// its frequency response, against the cut-at-the-plant evaluator.
TEST(Interconnection, TimeAndFrequencyPathsAgreeOnReferenceArchitecture) {
  Architecture arch = testing::reference_architecture();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0.1, 0.6);
  for (int i : arch.tunable_parameters()) {
    const Parameter& p = arch.parameter(i);
    if (p.name == "b" || p.name == "a") {
      arch.set_parameter(i, u01(rng) - 0.35);
    } else {
      arch.set_parameter(i, u01(rng));
    }
  }
  const std::vector<std::string> inputs = {"roll.cmd", "yaw.w_tc", "dlat", "dlon", "heave.cmd", "phi"};
  const std::vector<std::string> outputs = {"phi", "theta", "dlat", "dlon", "dcol", "roll.u_ff",
                                            "pitch.e_rate", "hdot"};
  std::vector<double> grid = logspace(0.01 * 2 * M_PI, 0.49 * 2 * M_PI / kTs, 37);
  ClosedLoopFrequencyResponse fr(arch, inputs, outputs, grid);
  std::vector<Eigen::MatrixXcd> out;
  for (int m = 0; m < arch.num_models(); ++m) {
    const StateSpace cl = arch.closed_loop(m, inputs, outputs);
    for (std::size_t k = 0; k < grid.size(); ++k) {
      fr.evaluate(static_cast<int>(k), out);
      // Dense LU on the closed-loop realisation: the independent reference.
      const Eigen::MatrixXcd h = frequency_response_dense(cl, grid[k]);
      const double scale = std::max(1.0, h.norm());
      EXPECT_LT((out[m] - h).norm() / scale, 1e-10) << "model " << m << " w " << grid[k];
    }
  }
}

TEST(Interconnection, ReferenceTemplateHas23TunableParameters) {
  Architecture arch = testing::reference_architecture();
  std::vector<std::string> names;
  for (int i : arch.tunable_parameters()) names.push_back(arch.parameter_ref(i).name);
  const std::vector<std::string> expected = {
      "roll.kP",  "roll.kI",  "roll.kD",  "roll.a",  "roll.b",  "roll.c",
      "pitch.kP", "pitch.kI", "pitch.kD", "pitch.a", "pitch.b", "pitch.c",
      "yaw.kP",   "yaw.kI",   "yaw.kD",   "yaw.a",   "yaw.b",   "yaw.c",
      "heave.kP", "heave.kI", "heave.a",  "heave.b", "heave.c"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(arch.num_models(), 3);
}

TEST(Interconnection, FrequencyDerivativesMatchFiniteDifferences) {
  Architecture arch = testing::reference_architecture();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u01(0.05, 0.5);
  for (int i : arch.tunable_parameters()) arch.set_parameter(i, u01(rng));
  const std::vector<std::string> inputs = {"dlat", "dlon", "dped", "dcol", "roll.cmd"};
  const std::vector<std::string> outputs = {"dlat", "dlon", "dped", "dcol", "phi"};
  std::vector<double> grid = {0.3, 4.0, 12.0, 60.0};
  ClosedLoopFrequencyResponse fr(arch, inputs, outputs, grid);
  testing::expect_grid_derivatives_match_finite_differences(arch, fr, 1e-6);
}

TEST(Interconnection, ClosedLoopRealizationDerivativesMatchFiniteDifferences) {
  Architecture arch = testing::reference_architecture();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.05, 0.5);
  for (int i : arch.tunable_parameters()) arch.set_parameter(i, u01(rng));
  const std::vector<std::string> inputs = {"roll.cmd", "heave.cmd", "dped"};
  const std::vector<std::string> outputs = {"phi", "roll.u_ff", "dcol", "roll.ref"};
  testing::expect_closed_loop_derivatives_match_finite_differences(arch, 1, inputs, outputs, 1e-6);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Interconnection, UnconnectedSignalIsNamedWithSuggestion) {
  Diagram d = unity_feedback(1.0);
  d.blocks[1].input_signals = {"ee"};
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(plant_block(first_order_plant(1.0), kTs));
  const std::string msg =
      error_of([&] { Architecture(std::move(d), std::move(plants), {"m"}); });
  EXPECT_NE(msg.find("block 'k' input 'in' reads signal 'ee'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'e'"), std::string::npos) << msg;
}

TEST(Interconnection, SignalDrivenTwiceIsNamed) {
  Diagram d = unity_feedback(1.0);
  d.blocks.push_back(block_instance("gain", "k2", {"e"}, {"u"}, {value("k", 1.0)}));
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(plant_block(first_order_plant(1.0), kTs));
  const std::string msg =
      error_of([&] { Architecture(std::move(d), std::move(plants), {"m"}); });
  EXPECT_NE(msg.find("signal 'u' is driven twice: by block 'k' output 'out' and by block 'k2'"),
            std::string::npos)
      << msg;
}

TEST(Interconnection, AlgebraicLoopIsNamed) {
  // e = r - v, v = 2 e: a loop of direct feedthrough inside the controller.
  Diagram d = unity_feedback(1.0);
  d.blocks[0] = block_instance("sum", "err", {"r", "v"}, {"e"}, {}, {1, -1});
  d.blocks.push_back(block_instance("gain", "fb", {"e"}, {"v"}, {value("k", 2.0)}));
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(plant_block(first_order_plant(1.0), kTs));
  const std::string msg =
      error_of([&] { Architecture(std::move(d), std::move(plants), {"m"}); });
  EXPECT_NE(msg.find("algebraic loop"), std::string::npos) << msg;
  EXPECT_NE(msg.find("err.out -> fb.out -> err.out"), std::string::npos) << msg;
}

// A parameter named with its block ("roll.notch.wz") is too far from its
// name ("roll.wz") for the edit distance: the hint tries the first and last
// parts.
TEST(Interconnection, BlockQualifiedParameterNameGetsTheShortName) {
  const Architecture arch = testing::reference_architecture();
  EXPECT_EQ(error_of([&] { arch.parameter_index("roll.notch.wz"); }),
            "no parameter named 'roll.notch.wz' (did you mean 'roll.wz'?)");
  EXPECT_EQ(error_of([&] { arch.parameter_index("roll.pid.kP"); }),
            "no parameter named 'roll.pid.kP' (did you mean 'roll.kP'?)");
}

// Setting several parameters at once rebuilds each block once: the closed
// loop is that of setting them one by one, a block whose values do not
// change keeps its revision, and a length mismatch is an input error.
TEST(Interconnection, SetParametersMatchesOneByOne) {
  Architecture together = testing::reference_architecture();
  Architecture one_by_one = testing::reference_architecture();
  const std::vector<int> tunables = together.tunable_parameters();
  Eigen::VectorXd values(static_cast<Eigen::Index>(tunables.size()));
  for (std::size_t i = 0; i < tunables.size(); ++i) {
    values[static_cast<Eigen::Index>(i)] = together.parameter(tunables[i]).value * (1.0 + 0.01 * i);
  }
  values[0] = together.parameter(tunables[0]).value;  // unchanged: roll.kP
  const int roll_pid = together.parameter_ref(tunables[0]).block;
  const int heave_ff = together.parameter_ref(tunables.back()).block;
  const std::uint64_t untouched = together.diagram().blocks[roll_pid].block->revision();
  together.set_parameters(tunables, values);
  for (std::size_t i = 0; i < tunables.size(); ++i) {
    one_by_one.set_parameter(tunables[i], values[static_cast<Eigen::Index>(i)]);
  }
  for (int m = 0; m < together.num_models(); ++m) {
    const StateSpace a = together.closed_loop(m, {"roll.cmd", "dlat"}, {"phi", "dlat"});
    const StateSpace b = one_by_one.closed_loop(m, {"roll.cmd", "dlat"}, {"phi", "dlat"});
    EXPECT_EQ(a.a(), b.a());
    EXPECT_EQ(a.b(), b.b());
    EXPECT_EQ(a.c(), b.c());
    EXPECT_EQ(a.d(), b.d());
  }
  // roll.pid's kI and kD changed, so it was rebuilt; set again to the same
  // values, nothing is.
  EXPECT_NE(together.diagram().blocks[roll_pid].block->revision(), untouched);
  const std::uint64_t after = together.diagram().blocks[heave_ff].block->revision();
  together.set_parameters(tunables, values);
  EXPECT_EQ(together.diagram().blocks[heave_ff].block->revision(), after);
  EXPECT_THROW(together.set_parameters(tunables, values.head(3)), InputError);
}

TEST(Interconnection, UnknownModelChannelIsNamed) {
  Diagram d = unity_feedback(1.0);
  d.plant_outputs = {"yy"};
  d.blocks[0].input_signals = {"r", "yy"};
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(plant_block(first_order_plant(1.0), kTs));
  const std::string msg =
      error_of([&] { Architecture(std::move(d), std::move(plants), {"m"}); });
  EXPECT_NE(msg.find("model 'm' has no output 'yy' (did you mean 'y'?)"), std::string::npos) << msg;
}

TEST(Interconnection, CopiesAreIndependent) {
  Architecture a = unity_loop(2.0, 1.0);
  Architecture b = a;
  b.set_parameter(b.parameter_index("k.k"), 3.0);
  EXPECT_EQ(a.parameter(a.parameter_index("k.k")).value, 1.0);
  EXPECT_EQ(b.parameter(b.parameter_index("k.k")).value, 3.0);
  const std::string msg = error_of([&] { a.parameter_index("k.kk"); });
  EXPECT_NE(msg.find("did you mean 'k.k'"), std::string::npos) << msg;
}

}  // namespace
}  // namespace aerotune
