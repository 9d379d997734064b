#include "aerotune/goals/sensitivity_goal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"
#include "goals/frequency_peaks.hpp"

namespace aerotune {

BoundProfile sensitivity_bound(const SensitivityGoalConfig& config) {
  const std::string ctx = location_prefix(config.common.location) + "sensitivity bound";
  if (!config.profile.empty()) return BoundProfile(config.profile, ctx);
  if (!std::isfinite(config.peak_db)) {
    throw InputError(fmt::format("{}: peak_db must be finite dB (got {})", ctx, config.peak_db));
  }
  if (std::isnan(config.low_db) || std::isnan(config.low_frequency_hz)) {
    return BoundProfile::flat(config.peak_db, ctx);
  }
  return BoundProfile::low_frequency_step(config.peak_db, config.low_db, config.low_frequency_hz,
                                          ctx);
}

namespace {

class SensitivityGoal final : public Goal {
 public:
  SensitivityGoal(const SensitivityGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "sensitivity" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config),
        bound_(sensitivity_bound(config)) {
    const std::string& ctx = config.common.location;
    points_ = config.points.empty() ? architecture.diagram().analysis_points : config.points;
    if (points_.empty()) {
      throw InputError(location_prefix(ctx) + "sensitivity: the architecture has no analysis points");
    }
    check_signals(points_, architecture, ctx);
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (std::find(points_.begin(), points_.begin() + i, points_[i]) != points_.begin() + i) {
        throw InputError(fmt::format("{}sensitivity: point '{}' is listed twice",
                                     location_prefix(ctx), points_[i]));
      }
    }
    if (config.peaks < 1) {
      throw InputError(fmt::format("{}sensitivity: peaks must be >= 1 (got {})",
                                   location_prefix(ctx), config.peaks));
    }
  }

  std::string kind() const override { return "sensitivity"; }
  int pieces_per_model() const override {
    return config_.peaks * static_cast<int>(points_.size());
  }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    std::vector<int> channels;
    for (const auto& point : points_) channels.push_back(context.frequency_channel(point, point));
    goals_detail::evaluate_channels(
        models(), static_cast<int>(points_.size()), config_.peaks,
        [&](int c, int model, GoalPiece* pieces) {
          goals_detail::ChannelMeasure measure;
          measure.channel = channels[c];
          measure.profile = &bound_;
          return goals_detail::channel_peak_pieces(context, measure, model, config_.peaks,
                                                   gradient, pieces);
        },
        [&](int c) { return points_[c]; }, out);
  }

 private:
  SensitivityGoalConfig config_;
  BoundProfile bound_;
  std::vector<std::string> points_;
};

}  // namespace

std::unique_ptr<Goal> make_sensitivity_goal(const SensitivityGoalConfig& config,
                                            const Architecture& architecture) {
  return std::make_unique<SensitivityGoal>(config, architecture);
}

}  // namespace aerotune
