#include "aerotune/goals/stability_goal.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "goals/pieces.hpp"
#include "goals/pole_measures.hpp"

namespace aerotune {

namespace {

class StabilityGoal final : public Goal {
 public:
  StabilityGoal(const StabilityGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "stability" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config) {
    const std::string pre = location_prefix(config.common.location) + "stability: ";
    if (!std::isfinite(config.min_decay)) {
      throw InputError(fmt::format("{}min_decay must be finite (got {})", pre, config.min_decay));
    }
    if (!(config.decay_scale > 0.0) || !std::isfinite(config.decay_scale)) {
      throw InputError(fmt::format("{}decay_scale must be > 0 (got {})", pre, config.decay_scale));
    }
    if (config.poles < 1) {
      throw InputError(fmt::format("{}poles must be >= 1 (got {})", pre, config.poles));
    }
    spec_ = {goals_detail::PoleMeasure::kDecay, config.min_decay, config.decay_scale};
  }

  std::string kind() const override { return "stability"; }
  bool stabilising() const override { return hard(); }
  int pieces_per_model() const override { return config_.poles; }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    out.resize(models().size());
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(pieces_per_model());
      context.closed_loop(v.model, gradient);
      const auto worst =
          goals_detail::pole_pieces(context, v.model, spec_, config_.poles, gradient, v.pieces.data());
      goals_detail::finish_value(v);
      v.where = worst.found ? fmt::format("pole {:.4g}{:+.4g}i 1/s (decay {:.4g} 1/s)",
                                          worst.s.real(), worst.s.imag(), -worst.s.real())
                            : std::string();
      v.frequency_hz = std::numeric_limits<double>::quiet_NaN();
    }
  }

 private:
  StabilityGoalConfig config_;
  goals_detail::PoleMeasureSpec spec_;
};

}  // namespace

std::unique_ptr<Goal> make_stability_goal(const StabilityGoalConfig& config,
                                          const Architecture& architecture) {
  return std::make_unique<StabilityGoal>(config, architecture);
}

}  // namespace aerotune
