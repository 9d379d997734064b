// The spec's goals and tuning sections: the reference spec's goals are the
// reference problem's, a goal read from YAML evaluates exactly as the same
// goal configured in code, and bad entries are reported where they are.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "io/io_test_helpers.hpp"

namespace aerotune {
namespace {

using testing::error_of;
using testing::read;
using testing::source;

const std::string kSpec = "specs/r50-inner-loop.yaml";

// The reference spec with `from` replaced by `to` (which must occur).
std::string edited(const std::string& from, const std::string& to) {
  std::string t = read(source(kSpec));
  const auto pos = t.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) t.replace(pos, from.size(), to);
  return t;
}

// The reference spec up to (not including) its goals section, plus `tail`.
std::string without_goals(const std::string& tail) {
  std::string t = read(source(kSpec));
  return t.substr(0, t.find("\n# The reference goals")) + "\n" + tail;
}

TEST(SpecGoals, ReferenceSpecHasTheReferenceGoals) {
  const TuningSpec s = load_tuning_spec(source(kSpec));
  ASSERT_EQ(s.goals.size(), 6u);
  const auto& m = std::get<MarginsGoalConfig>(s.goals[0]);
  EXPECT_EQ(m.common.name, "disk-margins");
  EXPECT_TRUE(m.common.hard);
  EXPECT_TRUE(m.common.models.empty());  // every model
  EXPECT_EQ(m.points, (std::vector<std::string>{"dlat", "dlon", "dped", "dcol"}));
  EXPECT_EQ(m.gain_margin_db, 6.0);
  EXPECT_EQ(m.phase_margin_deg, 45.0);
  EXPECT_EQ(m.method, MarginsMethod::kDisk);
  const auto& sens = std::get<SensitivityGoalConfig>(s.goals[1]);
  EXPECT_EQ(sens.peak_db, 5.0);
  EXPECT_EQ(sens.low_db, -21.2);
  EXPECT_EQ(sens.low_frequency_hz, 0.05);
  EXPECT_TRUE(sens.profile.empty());
  const auto& gain = std::get<GainGoalConfig>(s.goals[2]);
  EXPECT_EQ(gain.bound_db, 29.5);
  EXPECT_EQ(gain.axes.size(), 4u);
  const auto& ff = std::get<FeedforwardAuthorityGoalConfig>(s.goals[3]);
  EXPECT_EQ(ff.step_size, 1.0);
  EXPECT_EQ(ff.fraction, 0.3);
  EXPECT_EQ(ff.actuator_lower, -1.0);  // the template's actuator range
  EXPECT_EQ(ff.actuator_upper, 1.0);
  const auto& stab = std::get<StabilityGoalConfig>(s.goals[4]);
  EXPECT_EQ(stab.common.name, "stability");
  EXPECT_EQ(stab.min_decay, 0.01);
  const auto& step = std::get<StepTrackingGoalConfig>(s.goals[5]);
  EXPECT_FALSE(step.common.hard);
  EXPECT_EQ(step.horizon_s, 3.0);
  EXPECT_EQ(s.tuning.backend, TuneBackend::kNlopt);
  EXPECT_EQ(s.tuning.nlopt_algorithm, NloptAlgorithm::kSlsqp);
  EXPECT_EQ(s.tuning.starts, 8);
  EXPECT_EQ(s.tuning.seed, 1u);
  // The goals' grid is the spec's frequency grid.
  EXPECT_EQ(s.goal_context.grid.from_hz, 0.01);
  EXPECT_EQ(s.goal_context.grid.points, 400);
  EXPECT_EQ(s.goal_context.grid.to_hz, 0.0);  // just below Nyquist
}

// Two paths to the same goal: read from YAML, and configured in code.
TEST(SpecGoals, YamlGoalsEvaluateExactlyAsCodeConfiguredOnes) {
  const TuningSpec s = load_tuning_spec(source(kSpec));
  Architecture arch = build_architecture(s);
  // Feedforward on (the spec starts with c = 0), so every goal has a real measure.
  Eigen::VectorXd values = arch.parameter_values();
  for (int i = 0; i < arch.num_parameters(); ++i) {
    const std::string& name = arch.parameter_ref(i).name;
    if (name.size() > 2 && name.compare(name.size() - 2, 2, ".c") == 0) values[i] = 0.4;
    if (name.size() > 2 && name.compare(name.size() - 2, 2, ".b") == 0) values[i] = 0.3;
  }
  arch.set_parameter_values(values);
  const auto from_yaml = make_spec_goals(s, arch);
  ASSERT_EQ(from_yaml.size(), s.goals.size());

  SensitivityGoalConfig sens;
  sens.peak_db = 5;
  sens.low_db = -21.2;
  sens.low_frequency_hz = 0.05;
  FeedforwardAuthorityGoalConfig ff;  // defaults: 1-unit step, 0.3, [-1, 1], 3 s
  StepTrackingGoalConfig step;        // defaults: 3 s, every loop
  MarginsGoalConfig margins;  // defaults: 6 dB, 45 deg, disk
  margins.points = {"dlat", "dlon", "dped", "dcol"};
  sens.points = margins.points;
  const std::vector<std::pair<int, GoalConfig>> in_code = {
      {0, margins}, {1, sens}, {3, ff}, {5, step}};
  GoalContext context(arch, s.goal_context);
  context.prepare();
  for (const auto& [index, config] : in_code) {
    std::vector<GoalValue> a, b;
    from_yaml[index]->evaluate(context, true, a);
    make_goal(config, arch)->evaluate(context, true, b);
    ASSERT_EQ(a.size(), 3u);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].value, b[k].value) << from_yaml[index]->name() << " model " << k;
      ASSERT_EQ(a[k].pieces.size(), b[k].pieces.size());
      for (std::size_t p = 0; p < a[k].pieces.size(); ++p) {
        EXPECT_EQ((a[k].pieces[p].gradient - b[k].pieces[p].gradient).norm(), 0.0);
      }
    }
    EXPECT_GT(a[0].value, 0.0);  // a real measure, not padding
  }
}

TEST(SpecGoals, DefaultNamesAndTheImplicitStabilityGoal) {
  const TuningSpec s = parse_tuning_spec(without_goals(R"(goals:
  - {kind: margins, points: dlat}
  - {kind: margins, points: dlon, method: classical}
  - {kind: step_tracking, loops: [roll], models: [nominal], horizon_s: 2}
  - kind: sensitivity
    points: [dped]
    bound: [[0.05, -21.2], [0.05, 5], [10, 5]]
)"),
                                         source("specs/x.yaml"));
  ASSERT_EQ(s.goals.size(), 5u);
  EXPECT_EQ(std::get<MarginsGoalConfig>(s.goals[0]).common.name, "margins");
  EXPECT_EQ(std::get<MarginsGoalConfig>(s.goals[1]).common.name, "margins-2");
  EXPECT_EQ(std::get<MarginsGoalConfig>(s.goals[1]).method, MarginsMethod::kClassical);
  EXPECT_EQ(std::get<StepTrackingGoalConfig>(s.goals[2]).common.models,
            std::vector<std::string>{"nominal"});
  const auto& sens = std::get<SensitivityGoalConfig>(s.goals[3]);
  ASSERT_EQ(sens.profile.size(), 3u);
  EXPECT_EQ(sens.profile[1].frequency_hz, 0.05);
  EXPECT_EQ(sens.profile[1].gain_db, 5.0);
  // No stability entry: the implicit one, hard, 0.01 1/s.
  const auto& stab = std::get<StabilityGoalConfig>(s.goals[4]);
  EXPECT_EQ(stab.common.name, "stability");
  EXPECT_TRUE(stab.common.hard);
  EXPECT_EQ(stab.min_decay, 0.01);
  const Architecture arch = build_architecture(s);
  const auto goals = make_spec_goals(s, arch);
  EXPECT_EQ(goals[2]->models(), std::vector<int>{0});
}

// `axes:` names the goal's axes; `loops:`, its former name, still reads,
// and giving both is an error at the former one's line.
TEST(SpecGoals, AxesAndTheirFormerNameLoops) {
  const auto axes_of = [](const std::string& entry) {
    const TuningSpec s =
        parse_tuning_spec(without_goals("goals:\n  - " + entry + "\n"), source("specs/x.yaml"));
    return std::get<StepTrackingGoalConfig>(s.goals[0]).axes;
  };
  EXPECT_EQ(axes_of("{kind: step_tracking, axes: [roll, yaw]}"),
            (std::vector<std::string>{"roll", "yaw"}));
  EXPECT_EQ(axes_of("{kind: step_tracking, loops: [pitch]}"), std::vector<std::string>{"pitch"});
  const std::string msg = error_of([&] { axes_of("{kind: step_tracking, axes: [roll], loops: [yaw]}"); });
  EXPECT_NE(msg.find("'loops' is the former name of 'axes'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("goals[0].loops"), std::string::npos) << msg;
}

TEST(SpecGoals, BadEntriesNameFileLineAndKeyPath) {
  const std::string where = source("specs/x.yaml");
  const auto error = [&](const std::string& from, const std::string& to) {
    return error_of([&] { parse_tuning_spec(edited(from, to), where); });
  };
  std::string msg = error("kind: margins", "kind: margin");
  EXPECT_NE(msg.find(where + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("goals[0].kind: unknown goal kind 'margin' (did you mean 'margins'?)"),
            std::string::npos)
      << msg;
  msg = error("    gain_margin_db: 6", "    gain_margin: 6");
  EXPECT_NE(msg.find("goals[0]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'gain_margin_db'"), std::string::npos) << msg;
  // A point the architecture does not have: reported at the goal entry.
  msg = error("points: [dlat, dlon, dped, dcol]\n    gain", "points: [dlat, dlonn, dped, dcol]\n    gain");
  EXPECT_NE(msg.find(where + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("goals[0]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("dlonn"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'dlon'"), std::string::npos) << msg;
  msg = error("    low_frequency_hz: 0.05", "    low_frequency_hz: 0.05\n    bound: [[1, 0]]");
  EXPECT_NE(msg.find("goals[1]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("either bound"), std::string::npos) << msg;
  msg = error("    low_frequency_hz: 0.05", "");
  EXPECT_NE(msg.find("low_db and low_frequency_hz go together"), std::string::npos) << msg;
  msg = error("name: sensitivity", "name: disk-margins");
  EXPECT_NE(msg.find("goals[1].name: goal name 'disk-margins' used twice"), std::string::npos)
      << msg;
  msg = error("kind: stability               # every closed-loop pole decays at >= 0.01 1/s",
              "kind: stability\n    hard: false");
  EXPECT_NE(msg.find("always hard"), std::string::npos) << msg;
  msg = error("- kind: step_tracking", "- kind: step_tracking\n    models: [nominl]");
  EXPECT_NE(msg.find("nominl"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'nominal'"), std::string::npos) << msg;
}

TEST(SpecGoals, BadTuningOptionsNameTheLineAndTheRule) {
  const std::string where = source("specs/x.yaml");
  const auto error = [&](const std::string& from, const std::string& to) {
    return error_of([&] { parse_tuning_spec(edited(from, to), where); });
  };
  std::string msg = error("  starts: 8", "  strats: 8");
  EXPECT_NE(msg.find("tuning"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'starts'"), std::string::npos) << msg;
  msg = error("  starts: 8", "  starts: 0");
  EXPECT_NE(msg.find(where + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("starts = 0 violates starts >= 1"), std::string::npos) << msg;
  msg = error("backend: nlopt", "backend: ipot");
  EXPECT_NE(msg.find("tuning.backend: unknown backend 'ipot' (did you mean 'ipopt'?)"),
            std::string::npos)
      << msg;
  const TuningSpec s = parse_tuning_spec(edited("backend: nlopt", "backend: ipopt"), where);
  EXPECT_EQ(s.tuning.backend, TuneBackend::kIpopt);
}

}  // namespace
}  // namespace aerotune
