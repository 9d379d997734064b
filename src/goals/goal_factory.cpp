#include "aerotune/goals/goal_factory.hpp"

#include <fmt/format.h>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

const std::vector<std::string>& goal_kinds() {
  static const std::vector<std::string> kinds = {
      "margins", "sensitivity", "gain", "feedforward_authority", "step_tracking", "poles",
      "stability", "controller_poles", "actuator_use", "overshoot", "variance", "rejection",
      "tracking", "min_loop_gain", "max_loop_gain", "loop_shape"};
  return kinds;
}

const std::vector<std::string>& goal_kind_summaries() {
  static const std::vector<std::string> summaries = {
      "disk (or classical) gain and phase margins at analysis points, loop at a time",
      "|S| at analysis points under a bound profile (dB over frequency)",
      "largest gain between signals: pairs, feedforward paths, or ||W T W||_inf between signal "
      "vectors (exact H-infinity norm)",
      "the feedforward share of the actuator command after a command step",
      "step-response gap to the reference model (soft by default)",
      "closed-loop poles: minimum decay rate, minimum damping, maximum frequency",
      "every closed-loop pole stable with a minimum decay rate (added when absent)",
      "poles of the tunable controller blocks in a region (stable, damped, not too fast)",
      "peak actuator command after a command step within a share of its range; its total "
      "variation",
      "step overshoot (%) of each axis's controlled variable",
      "output variance for white-noise inputs (H2)",
      "attenuation of a disturbance entering at a named signal, under a profile (dB over "
      "frequency)",
      "frequency-domain tracking error to the reference model, under a profile (soft by "
      "default)",
      "loop gain at analysis points at least a profile where it is above 0 dB (as |S| <= 1/G)",
      "loop gain at analysis points at most a profile where it is below 0 dB (as |T| <= G)",
      "loop gain at analysis points shaped as a profile: min_loop_gain below its crossover, "
      "max_loop_gain above"};
  return summaries;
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
  if (kind == kinds[7]) return ControllerPolesGoalConfig{};
  if (kind == kinds[8]) return ActuatorUseGoalConfig{};
  if (kind == kinds[9]) return OvershootGoalConfig{};
  if (kind == kinds[10]) return VarianceGoalConfig{};
  if (kind == kinds[11]) return RejectionGoalConfig{};
  if (kind == kinds[12]) return TrackingGoalConfig{};
  if (kind == kinds[13]) return MinLoopGainGoalConfig{};
  if (kind == kinds[14]) return MaxLoopGainGoalConfig{};
  if (kind == kinds[15]) return LoopShapeGoalConfig{};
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
    std::unique_ptr<Goal> operator()(const ControllerPolesGoalConfig& c) const {
      return make_controller_poles_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const ActuatorUseGoalConfig& c) const {
      return make_actuator_use_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const OvershootGoalConfig& c) const {
      return make_overshoot_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const VarianceGoalConfig& c) const {
      return make_variance_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const RejectionGoalConfig& c) const {
      return make_rejection_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const TrackingGoalConfig& c) const {
      return make_tracking_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const MinLoopGainGoalConfig& c) const {
      return make_min_loop_gain_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const MaxLoopGainGoalConfig& c) const {
      return make_max_loop_gain_goal(c, arch);
    }
    std::unique_ptr<Goal> operator()(const LoopShapeGoalConfig& c) const {
      return make_loop_shape_goal(c, arch);
    }
  };
  return std::visit(Visitor{architecture}, config);
}

}  // namespace aerotune
