#include "aerotune/goals/rejection_goal.hpp"

#include <fmt/format.h>

#include "aerotune/core/error.hpp"
#include "goals/frequency_peaks.hpp"

namespace aerotune {

namespace {

BoundProfile rejection_bound(const RejectionGoalConfig& config) {
  const std::string ctx = location_prefix(config.common.location) + "rejection bound";
  if (config.profile.empty()) throw InputError(ctx + ": needs at least one [frequency_hz, gain_db] point");
  return BoundProfile(config.profile, ctx);
}

class RejectionGoal final : public Goal {
 public:
  RejectionGoal(const RejectionGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "rejection" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config),
        bound_(rejection_bound(config)) {
    const std::string pre = location_prefix(config.common.location) + "rejection: ";
    if (config.disturbance.empty()) throw InputError(pre + "needs the disturbance's signal");
    check_signals({config.disturbance}, architecture, config.common.location);
    outputs_ = config.outputs;
    if (outputs_.empty()) {
      for (const AxisSpec& axis : architecture.diagram().axes) {
        if (!axis.controlled.empty()) outputs_.push_back(axis.controlled);
      }
      if (outputs_.empty()) throw InputError(pre + "no output given and no axis has a controlled variable");
    }
    check_signals(outputs_, architecture, config.common.location);
    if (config.peaks < 1) throw InputError(fmt::format("{}peaks must be >= 1 (got {})", pre, config.peaks));
  }

  std::string kind() const override { return "rejection"; }
  int pieces_per_model() const override { return config_.peaks * static_cast<int>(outputs_.size()); }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    std::vector<int> channels;
    for (const auto& y : outputs_) channels.push_back(context.frequency_channel(config_.disturbance, y));
    goals_detail::evaluate_channels(
        models(), static_cast<int>(outputs_.size()), config_.peaks,
        [&](int c, int model, GoalPiece* pieces) {
          goals_detail::ChannelMeasure measure;
          measure.channel = channels[c];
          measure.profile = &bound_;
          return goals_detail::channel_peak_pieces(context, measure, model, config_.peaks, gradient, pieces);
        },
        [&](int c) { return config_.disturbance + " -> " + outputs_[c]; }, out);
  }

 private:
  RejectionGoalConfig config_;
  BoundProfile bound_;
  std::vector<std::string> outputs_;
};

}  // namespace

std::unique_ptr<Goal> make_rejection_goal(const RejectionGoalConfig& config,
                                          const Architecture& architecture) {
  return std::make_unique<RejectionGoal>(config, architecture);
}

}  // namespace aerotune
