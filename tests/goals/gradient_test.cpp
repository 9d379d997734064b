// Every goal's piece gradients against central finite differences, on the
// small loop and at random points of the reference architecture.
#include <gtest/gtest.h>

#include "aerotune/goals/goal_factory.hpp"
#include "goals/goal_test_helpers.hpp"

namespace aerotune {
namespace {

std::vector<std::unique_ptr<Goal>> every_goal_kind(const Architecture& arch, bool small) {
  std::vector<std::unique_ptr<Goal>> goals;
  goals.push_back(make_goal(MarginsGoalConfig{}, arch));
  MarginsGoalConfig classical;
  classical.common.name = "margins (classical)";
  classical.method = MarginsMethod::kClassical;
  goals.push_back(make_goal(classical, arch));
  SensitivityGoalConfig s;
  if (small) {
    s.profile = {{0.1, -12.0}, {1.0, -6.0}, {1.0, -2.0}, {10.0, 0.0}};
  } else {
    s.peak_db = 5.0;
    s.low_db = -21.2;
    s.low_frequency_hz = 0.05;
  }
  goals.push_back(make_goal(s, arch));
  GainGoalConfig g;
  g.bound_db = 29.5;
  goals.push_back(make_goal(g, arch));
  if (small) {
    GainGoalConfig cross;  // a closed-loop transfer that sees the plant
    cross.common.name = "gain cmd -> y";
    cross.pairs = {{"cmd", "y"}, {"u", "y"}};
    goals.push_back(make_goal(cross, arch));
  }
  goals.push_back(make_goal(FeedforwardAuthorityGoalConfig{}, arch));
  goals.push_back(make_goal(StepTrackingGoalConfig{}, arch));
  PolesGoalConfig poles;
  poles.min_decay = 0.5;
  poles.min_damping = 0.7;
  poles.max_frequency_rad_s = 50.0;
  goals.push_back(make_goal(poles, arch));
  goals.push_back(make_goal(StabilityGoalConfig{}, arch));
  return goals;
}

// Pole-based goals get a larger step and the fourth-order difference: a
// clustered pair of closed-loop poles near z = 1 carries rounding noise of
// up to ~1e-8, which a small step amplifies, and a plain central difference
// with a step large enough to drown it has a truncation error at the 1e-5
// tolerance (step 1e-4 passed or failed with the eigensolver's rounding).
void check_every_goal(Architecture& arch, GoalContext& context,
                      const std::vector<std::unique_ptr<Goal>>& goals) {
  std::vector<const Goal*> frequency_and_time, poles;
  for (const auto& g : goals) {
    (g->kind() == "poles" || g->kind() == "stability" ? poles : frequency_and_time).push_back(g.get());
  }
  testing::expect_gradients_match_fd(arch, context, frequency_and_time);
  testing::expect_gradients_match_fd(arch, context, poles, 1e-5, 1e-3, 1e-3, true);
}

TEST(Gradients, SmallPiLoopWithDelay) {
  testing::SmallLoopOptions o;
  o.pi = true;
  o.k = 2.0;
  o.ki = 15.0;
  o.delay = true;
  o.ff_on_ref = true;
  o.g = 0.9;
  o.zeta = 0.8;  // distinct filter poles: a defective double pole has no derivative
  Architecture arch = testing::small_loop(o);
  GoalContext context(arch);
  const auto goals = every_goal_kind(arch, true);
  check_every_goal(arch, context, goals);
}

TEST(Gradients, ReferenceArchitectureRandomPointA) {
  Architecture arch = testing::reference_architecture();
  testing::set_reference_point(arch, 21);
  GoalContext context(arch);
  const auto goals = every_goal_kind(arch, false);
  check_every_goal(arch, context, goals);
}

TEST(Gradients, ReferenceArchitectureRandomPointB) {
  Architecture arch = testing::reference_architecture();
  testing::set_reference_point(arch, 22, 0.5);
  GoalContext context(arch);
  const auto goals = every_goal_kind(arch, false);
  check_every_goal(arch, context, goals);
}

}  // namespace
}  // namespace aerotune
