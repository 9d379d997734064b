// Goal configs and the factory: kinds, defaults, piece counts, and bad
// settings reported with the config's context and a suggestion.
#include <gtest/gtest.h>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_factory.hpp"
#include "goals/goal_test_helpers.hpp"

namespace aerotune {
namespace {

std::string error_of(const GoalConfig& config, const Architecture& arch) {
  try {
    make_goal(config, arch);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(GoalFactory, KindsDefaultsAndPieceCounts) {
  Architecture arch = testing::reference_architecture();
  EXPECT_EQ(goal_kinds().size(), 16u);
  EXPECT_EQ(goal_kind_summaries().size(), goal_kinds().size());
  for (const std::string& kind : goal_kinds()) {
    GoalConfig c = default_goal_config(kind);
    EXPECT_EQ(goal_kind(c), kind);
    if (kind == "poles") std::get<PolesGoalConfig>(c).min_damping = 0.5;
    if (kind == "variance") c = VarianceGoalConfig{{}, {"roll.cmd"}, {"dlat"}};
    if (kind == "rejection") c = RejectionGoalConfig{{}, "dlat", {}, {{1.0, -10.0}}};
    if (kind == "min_loop_gain") std::get<MinLoopGainGoalConfig>(c).profile = {{0.1, 20.0}, {1.0, 0.0}};
    if (kind == "max_loop_gain") std::get<MaxLoopGainGoalConfig>(c).profile = {{2.0, 0.0}, {20.0, -20.0}};
    if (kind == "loop_shape") std::get<LoopShapeGoalConfig>(c).profile = {{0.1, 20.0}, {10.0, -20.0}};
    const auto goal = make_goal(c, arch);
    EXPECT_EQ(goal->kind(), kind);
    EXPECT_EQ(goal->name(), kind == "stability" ? "stability" : kind);
    EXPECT_EQ(goal->hard(), kind != "step_tracking" && kind != "tracking") << kind;
    // Only the (hard) stability goal is met first by the tuner at an unstable start.
    EXPECT_EQ(goal->stabilising(), kind == "stability") << kind;
    EXPECT_EQ(goal->models(), (std::vector<int>{0, 1, 2}));
  }
  StabilityGoalConfig soft_stability;
  soft_stability.common.hard = false;
  EXPECT_FALSE(make_goal(soft_stability, arch)->stabilising());
  // 4 analysis points x 3 peaks; 4 loops x (3 peaks + steady state); 4 loops.
  EXPECT_EQ(make_goal(MarginsGoalConfig{}, arch)->pieces_per_model(), 12);
  EXPECT_EQ(make_goal(FeedforwardAuthorityGoalConfig{}, arch)->pieces_per_model(), 16);
  EXPECT_EQ(make_goal(StepTrackingGoalConfig{}, arch)->pieces_per_model(), 4);
  PolesGoalConfig p;
  p.min_decay = 0.1;
  p.max_frequency_rad_s = 100;
  p.poles = 2;
  EXPECT_EQ(make_goal(p, arch)->pieces_per_model(), 4);
  SensitivityGoalConfig s;
  s.points = {"dlat"};
  s.common.models = {arch.model_name(2), arch.model_name(0)};
  const auto goal = make_goal(s, arch);
  EXPECT_EQ(goal->pieces_per_model(), 3);
  EXPECT_EQ(goal->models(), (std::vector<int>{2, 0}));
}

TEST(GoalFactory, EvaluateFillsEveryPieceWithFixedCounts) {
  Architecture arch = testing::reference_architecture();
  testing::set_reference_point(arch, 41);
  GoalContext context(arch);
  std::vector<GoalValue> out;
  context.prepare();
  for (const std::string& kind : goal_kinds()) {
    GoalConfig c = default_goal_config(kind);
    if (kind == "poles") std::get<PolesGoalConfig>(c).min_damping = 0.5;
    if (kind == "variance") c = VarianceGoalConfig{{}, {"roll.cmd"}, {"dlat"}};
    if (kind == "rejection") c = RejectionGoalConfig{{}, "dlat", {}, {{1.0, -10.0}}};
    if (kind == "min_loop_gain") std::get<MinLoopGainGoalConfig>(c).profile = {{0.1, 20.0}, {1.0, 0.0}};
    if (kind == "max_loop_gain") std::get<MaxLoopGainGoalConfig>(c).profile = {{2.0, 0.0}, {20.0, -20.0}};
    if (kind == "loop_shape") std::get<LoopShapeGoalConfig>(c).profile = {{0.1, 20.0}, {10.0, -20.0}};
    const auto goal = make_goal(c, arch);
    goal->evaluate(context, false, out);
    ASSERT_EQ(out.size(), 3u) << kind;
    for (const GoalValue& v : out) {
      ASSERT_EQ(static_cast<int>(v.pieces.size()), goal->pieces_per_model()) << kind;
      double best = 0.0;
      bool any = false;
      for (const GoalPiece& piece : v.pieces) {
        EXPECT_EQ(piece.gradient.size(), context.num_tunables()) << kind;
        EXPECT_TRUE(std::isfinite(piece.value)) << kind;
        if (!piece.active) {
          EXPECT_EQ(piece.value, 0.0) << kind;
          continue;
        }
        best = any ? std::max(best, piece.value) : piece.value;
        any = true;
      }
      EXPECT_EQ(v.value, best) << kind;
      EXPECT_FALSE(v.where.empty()) << kind;
    }
  }
}

TEST(GoalFactory, BadSettingsAreNamedWithSuggestions) {
  Architecture arch = testing::reference_architecture();
  MarginsGoalConfig m;
  m.common.location = "spec.yaml:30: goals[0]";
  m.points = {"dlta"};
  EXPECT_NE(error_of(m, arch).find("spec.yaml:30: goals[0]: "), std::string::npos) << error_of(m, arch);
  EXPECT_NE(error_of(m, arch).find("did you mean 'dlat'"), std::string::npos) << error_of(m, arch);
  m.points = {};
  m.common.models = {"r50-hovr"};
  EXPECT_EQ(error_of(m, arch), "spec.yaml:30: goals[0]: unknown model 'r50-hovr' (did you mean '" +
                                   arch.model_name(0) + "'?)");
  m.common.models = {};
  m.peaks = 0;
  EXPECT_EQ(error_of(m, arch), "spec.yaml:30: goals[0]: margins: peaks must be >= 1 (got 0)");
  m.peaks = 3;
  m.phase_margin_deg = 95.0;
  EXPECT_NE(error_of(m, arch).find("needs a disk of size"), std::string::npos);

  StepTrackingGoalConfig t;
  t.common.location = "spec.yaml:41: goals[3]";
  t.axes = {"rol"};
  EXPECT_EQ(error_of(t, arch),
            "spec.yaml:41: goals[3]: unknown axis 'rol' (did you mean 'roll'?)");
  t.axes = {"roll", "roll"};
  EXPECT_EQ(error_of(t, arch), "spec.yaml:41: goals[3]: axis 'roll' is listed twice");
  t.axes = {};
  t.target_gap = 0.0;
  EXPECT_EQ(error_of(t, arch), "spec.yaml:41: goals[3]: step_tracking: target_gap must be > 0 (got 0)");

  FeedforwardAuthorityGoalConfig f;
  f.actuator_lower = 1.0;
  EXPECT_EQ(error_of(f, arch),
            "feedforward_authority: actuator range needs finite lower < upper (got [1, 1])");
  PolesGoalConfig p;
  EXPECT_EQ(error_of(p, arch),
            "poles: set at least one of min_decay, min_damping, max_frequency_rad_s");
  GainGoalConfig g;
  g.pairs = {{"roll.rate_ref", "roll.uff"}};
  EXPECT_NE(error_of(g, arch).find("did you mean 'roll.u_ff'"), std::string::npos) << error_of(g, arch);
  SensitivityGoalConfig s;
  s.profile = {{1.0, 0.0}, {0.5, 3.0}};
  EXPECT_EQ(error_of(s, arch),
            "sensitivity bound: point 2: frequencies must not decrease (0.5 Hz follows 1 Hz)");
  try {
    default_goal_config("margin", "spec.yaml:9: goals[1].kind");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "spec.yaml:9: goals[1].kind: unknown goal kind 'margin' (did you mean 'margins'?)");
  }
}

}  // namespace
}  // namespace aerotune
