#include "aerotune/goals/gain_goal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"
#include "goals/frequency_peaks.hpp"
#include "goals/vector_gain.hpp"

namespace aerotune {

namespace {

class GainGoal final : public Goal {
 public:
  GainGoal(const GainGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "gain" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config) {
    const std::string& ctx = config.common.location;
    pairs_ = config.pairs;
    if (pairs_.empty()) {
      const auto loops = resolve_axes(
          config.axes, architecture, ctx,
          [](const AxisSpec& l) { return !l.feedforward_input.empty() && !l.feedforward_output.empty(); },
          "feedforward path (feedforward_input and feedforward_output)");
      for (int l : loops) {
        const AxisSpec& loop = architecture.diagram().axes[l];
        pairs_.push_back({loop.feedforward_input, loop.feedforward_output});
      }
    } else if (!config.axes.empty()) {
      throw InputError(location_prefix(ctx) + "gain: give either signal pairs or loops, not both");
    }
    if (config.input_weight || config.output_weight) {
      throw InputError(location_prefix(ctx) +
                       "gain: weights apply to the vector form (inputs and outputs)");
    }
    for (const GainPair& p : pairs_) check_signals({p.from, p.to}, architecture, ctx);
    if (!std::isfinite(config.bound_db)) {
      throw InputError(fmt::format("{}gain: bound_db must be finite dB (got {})",
                                   location_prefix(ctx), config.bound_db));
    }
    if (config.peaks < 1) {
      throw InputError(
          fmt::format("{}gain: peaks must be >= 1 (got {})", location_prefix(ctx), config.peaks));
    }
    inverse_bound_ = std::pow(10.0, -config.bound_db / 20.0);
  }

  std::string kind() const override { return "gain"; }
  int pieces_per_model() const override { return config_.peaks * static_cast<int>(pairs_.size()); }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    std::vector<int> channels;
    for (const GainPair& pair : pairs_) channels.push_back(context.frequency_channel(pair.from, pair.to));
    goals_detail::evaluate_channels(
        models(), static_cast<int>(pairs_.size()), config_.peaks,
        [&](int c, int model, GoalPiece* pieces) {
          goals_detail::ChannelMeasure measure;
          measure.channel = channels[c];
          measure.scale = inverse_bound_;
          return goals_detail::channel_peak_pieces(context, measure, model, config_.peaks,
                                                   gradient, pieces);
        },
        [&](int c) { return pairs_[c].from + " -> " + pairs_[c].to; }, out);
  }

 private:
  GainGoalConfig config_;
  std::vector<GainPair> pairs_;
  double inverse_bound_ = 1.0;
};

}  // namespace

std::unique_ptr<Goal> make_gain_goal(const GainGoalConfig& config, const Architecture& architecture) {
  if (!config.inputs.empty() || !config.outputs.empty()) {
    return goals_detail::make_vector_gain_goal(config, architecture);
  }
  return std::make_unique<GainGoal>(config, architecture);
}

}  // namespace aerotune
