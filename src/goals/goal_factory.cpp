#include "aerotune/goals/goal_factory.hpp"

#include <fmt/format.h>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

const std::vector<std::string>& goal_kinds() {
  static const std::vector<std::string> kinds = {
      "margins", "sensitivity", "gain", "feedforward_authority", "step_tracking", "poles",
      "stability"};
  return kinds;
}

std::string goal_kind(const GoalConfig& config) { return goal_kinds().at(config.index()); }

GoalConfig default_goal_config(const std::string& kind, const std::string& context) {
  const auto& kinds = goal_kinds();
  if (kind == kinds[0]) return MarginsGoalConfig{};
  if (kind == kinds[1]) return SensitivityGoalConfig{};
  if (kind == kinds[2]) return GainGoalConfig{};
  if (kind == kinds[3]) return FeedforwardAuthorityGoalConfig{};
  if (kind == kinds[4]) return StepTrackingGoalConfig{};
  if (kind == kinds[5]) return PolesGoalConfig{};
  if (kind == kinds[6]) return StabilityGoalConfig{};
  throw InputError(fmt::format("{}unknown goal kind '{}'{}",
                               context.empty() ? std::string() : context + ": ", kind,
                               did_you_mean(kind, kinds)));
}

std::unique_ptr<Goal> make_goal(const GoalConfig& config, const Architecture& architecture) {
  struct Visitor {
    const Architecture& arch;
    std::unique_ptr<Goal> operator()(const MarginsGoalConfig& c) const {
      return make_margins_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const SensitivityGoalConfig& c) const {
      return make_sensitivity_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const GainGoalConfig& c) const { return make_gain_goal(c, arch); }
    std::unique_ptr<Goal> operator()(const FeedforwardAuthorityGoalConfig& c) const {
      return make_feedforward_authority_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const StepTrackingGoalConfig& c) const {
      return make_step_tracking_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const PolesGoalConfig& c) const {
      return make_poles_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const StabilityGoalConfig& c) const {
      return make_stability_goal(c, arch);
    }
  };
  return std::visit(Visitor{architecture}, config);
}

}  // namespace aerotune
