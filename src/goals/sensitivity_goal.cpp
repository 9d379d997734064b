#include "aerotune/goals/sensitivity_goal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"
#include "frequency_peaks.hpp"

namespace aerotune {

BoundProfile sensitivity_bound(const SensitivityGoalConfig& config) {
  const std::string ctx = context_prefix(config.common.context) + "sensitivity bound";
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
    const std::string& ctx = config.common.context;
    points_ = config.points.empty() ? architecture.diagram().analysis_points : config.points;
    if (points_.empty()) {
      throw InputError(context_prefix(ctx) + "sensitivity: the architecture has no analysis points");
    }
    check_signals(points_, architecture, ctx);
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (std::find(points_.begin(), points_.begin() + i, points_[i]) != points_.begin() + i) {
        throw InputError(fmt::format("{}sensitivity: point '{}' is listed twice",
                                     context_prefix(ctx), points_[i]));
      }
    }
    if (config.peaks < 1) {
      throw InputError(fmt::format("{}sensitivity: peaks must be >= 1 (got {})",
                                   context_prefix(ctx), config.peaks));
    }
  }

  std::string kind() const override { return "sensitivity"; }
  int pieces_per_model() const override {
    return config_.peaks * static_cast<int>(points_.size());
  }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    std::vector<int> channels;
    for (const auto& point : points_) channels.push_back(context.frequency_channel(point, point));
    out.resize(models().size());
    const int k = config_.peaks;
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(pieces_per_model());
      double best = -1.0, best_w = std::numeric_limits<double>::quiet_NaN();
      int best_point = -1;
      for (std::size_t p = 0; p < points_.size(); ++p) {
        goals_detail::ChannelMeasure measure;
        measure.channel = channels[p];
        measure.profile = &bound_;
        const auto peaks = goals_detail::channel_peak_pieces(context, measure, v.model, k, gradient,
                                                             v.pieces.data() + p * k);
        if (peaks.peak_value > best) {
          best = peaks.peak_value;
          best_w = peaks.peak_rad_s;
          best_point = static_cast<int>(p);
        }
      }
      goals_detail::finish_value(v);
      v.frequency_hz = best_w / (2.0 * M_PI);
      v.where = std::isfinite(best_w)
                    ? fmt::format("{} at {:.4g} Hz", points_[best_point], v.frequency_hz)
                    : std::string();
    }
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
