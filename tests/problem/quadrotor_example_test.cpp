// The shipped quadrotor example (examples/quadrotor-attitude): its
// explicit spec loads with the PID's options and the library's goals, the
// expansion (`spec expand`) writes the options back and reloads to the same
// closed loop, and vector ports bind numbered ports.
#include <gtest/gtest.h>

#include <algorithm>

#include "aerotune/blocks/pid.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "io/io_test_helpers.hpp"

namespace aerotune {
namespace {

using testing::read;
using testing::source;

std::string example() { return source("examples/quadrotor-attitude/quadrotor-attitude-spec.yaml"); }

TEST(QuadrotorExample, LoadsWithTheTwoDofPidAndTheLibraryGoals) {
  const TuningSpec s = load_tuning_spec(example());
  EXPECT_DOUBLE_EQ(s.diagram.sample_time, 0.004);
  const Block* pid = nullptr;
  for (const auto& b : s.diagram.blocks) {
    if (b.block->name() == "roll.rate") pid = b.block.get();
  }
  ASSERT_NE(pid, nullptr);
  const auto& options = dynamic_cast<const PidBlock&>(*pid).options();
  EXPECT_EQ(options.form, PidOptions::Form::kTwoDof);
  EXPECT_TRUE(options.derivative_on_measurement);
  EXPECT_EQ(options.derivative_filter, PidOptions::Filter::kTf);
  EXPECT_EQ(pid->num_states(), 2);
  std::vector<std::string> kinds;
  for (const auto& g : s.goals) kinds.push_back(goal_kind(g));
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "actuator_use"), kinds.end());
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "overshoot"), kinds.end());
  const Architecture arch = build_architecture(s);
  EXPECT_EQ(arch.tunable_parameters().size(), 8u);  // per axis: angle k, kP, kI, kD
}

TEST(QuadrotorExample, ExpansionKeepsTheOptionsAndTheClosedLoop) {
  const TuningSpec s = load_tuning_spec(example());
  std::string text = read(example());
  const auto start = text.find("architecture:");
  const auto end = text.find("frequency_grid:");
  const std::string expanded = diagram_to_yaml(s.diagram);
  EXPECT_NE(expanded.find("options: {form: two_dof, derivative_filter: Tf, derivative_on: measurement}"),
            std::string::npos)
      << expanded;
  text = text.substr(0, start) + expanded + "\n" + text.substr(end);
  const TuningSpec e = parse_tuning_spec(text, example());
  const Architecture a = build_architecture(s), b = build_architecture(e);
  ASSERT_EQ(a.num_parameters(), b.num_parameters());
  const StateSpace ca = a.closed_loop(0, {"roll.cmd"}, {"phi", "u_roll"});
  const StateSpace cb = b.closed_loop(0, {"roll.cmd"}, {"phi", "u_roll"});
  EXPECT_EQ((ca.a() - cb.a()).norm(), 0.0);
  EXPECT_EQ((ca.c() - cb.c()).norm(), 0.0);
}

TEST(QuadrotorExample, VectorPortsBindNumberedPorts) {
  std::string text = read(example());
  // A 2 x 2 cross-feed from the rates to the PID outputs' sums, bound as vectors.
  const std::string block =
      "    - name: cross\n      type: matrix_gain\n      options: {outputs: 2, inputs: 2}\n"
      "      inputs: {in: [p, q]}\n      outputs: {out: [cross.r, cross.p]}\n";
  text.replace(text.find("  axes:\n"), 0, block);
  const TuningSpec s = parse_tuning_spec(text, example());
  const auto& inst = s.diagram.blocks.back();
  EXPECT_EQ(inst.input_signals, (std::vector<std::string>{"p", "q"}));
  EXPECT_EQ(inst.output_signals, (std::vector<std::string>{"cross.r", "cross.p"}));
  std::string bad = text;
  bad.replace(bad.find("in: [p, q]"), 10, "in: [p, q, p]");
  EXPECT_THROW(parse_tuning_spec(bad, example()), InputError);
}

}  // namespace
}  // namespace aerotune
