#include "aerotune/goals/tracking_goal.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "goals/frequency_peaks.hpp"

namespace aerotune {

namespace {

BoundProfile tracking_bound(const TrackingGoalConfig& config) {
  const std::string ctx = location_prefix(config.common.location) + "tracking bound";
  if (!config.profile.empty()) return BoundProfile(config.profile, ctx);
  if (!(config.max_error > 0.0) || !std::isfinite(config.max_error)) {
    throw InputError(fmt::format("{}: max_error must be a fraction > 0 (got {})", ctx,
                                 config.max_error));
  }
  return BoundProfile::flat(20.0 * std::log10(config.max_error), ctx);
}

class TrackingGoal final : public Goal {
 public:
  TrackingGoal(const TrackingGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "tracking" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config),
        bound_(tracking_bound(config)) {
    const std::string pre = location_prefix(config.common.location) + "tracking: ";
    const std::vector<int> axes = resolve_axes(
        config.axes, architecture, config.common.location,
        [](const AxisSpec& a) {
          return !a.command.empty() && !a.controlled.empty() && !a.reference.empty();
        },
        "command, controlled variable and reference");
    for (int a : axes) {
      const AxisSpec& axis = architecture.diagram().axes[a];
      commands_.push_back(axis.command);
      controlled_.push_back(axis.controlled);
      references_.push_back(axis.reference);
      names_.push_back(axis.name);
    }
    if (config.peaks < 1) throw InputError(fmt::format("{}peaks must be >= 1 (got {})", pre, config.peaks));
  }

  std::string kind() const override { return "tracking"; }
  int pieces_per_model() const override { return config_.peaks * static_cast<int>(names_.size()); }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    std::vector<int> y, ref;
    for (std::size_t a = 0; a < names_.size(); ++a) {
      y.push_back(context.frequency_channel(commands_[a], controlled_[a]));
      ref.push_back(context.frequency_channel(commands_[a], references_[a]));
    }
    goals_detail::evaluate_channels(
        models(), static_cast<int>(names_.size()), config_.peaks,
        [&](int a, int model, GoalPiece* pieces) {
          goals_detail::ChannelMeasure measure;
          measure.channel = y[a];
          measure.subtract_channel = ref[a];
          measure.profile = &bound_;
          return goals_detail::channel_peak_pieces(context, measure, model, config_.peaks,
                                                   gradient, pieces);
        },
        [&](int a) { return names_[a]; }, out);
  }

 private:
  TrackingGoalConfig config_;
  BoundProfile bound_;
  std::vector<std::string> commands_, controlled_, references_, names_;
};

}  // namespace

std::unique_ptr<Goal> make_tracking_goal(const TrackingGoalConfig& config,
                                         const Architecture& architecture) {
  return std::make_unique<TrackingGoal>(config, architecture);
}

}  // namespace aerotune
