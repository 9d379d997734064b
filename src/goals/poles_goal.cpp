#include "aerotune/goals/poles_goal.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "goals/pieces.hpp"
#include "goals/pole_measures.hpp"

namespace aerotune {

namespace {

class PolesGoal final : public Goal {
 public:
  PolesGoal(const PolesGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "poles" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config) {
    const std::string pre = location_prefix(config.common.location) + "poles: ";
    using goals_detail::PoleMeasure;
    if (!std::isnan(config.min_decay)) {
      if (!std::isfinite(config.min_decay)) {
        throw InputError(fmt::format("{}min_decay must be finite (got {})", pre, config.min_decay));
      }
      if (!(config.decay_scale > 0.0) || !std::isfinite(config.decay_scale)) {
        throw InputError(
            fmt::format("{}decay_scale must be > 0 (got {})", pre, config.decay_scale));
      }
      specs_.push_back({PoleMeasure::kDecay, config.min_decay, config.decay_scale});
    }
    if (!std::isnan(config.min_damping)) {
      if (!(config.min_damping >= -1.0 && config.min_damping <= 1.0)) {
        throw InputError(
            fmt::format("{}min_damping must be in [-1, 1] (got {})", pre, config.min_damping));
      }
      specs_.push_back({PoleMeasure::kDamping, config.min_damping, 1.0});
    }
    if (!std::isnan(config.max_frequency_rad_s)) {
      if (!(config.max_frequency_rad_s > 0.0) || !std::isfinite(config.max_frequency_rad_s)) {
        throw InputError(fmt::format("{}max_frequency_rad_s must be > 0 (got {})", pre,
                                     config.max_frequency_rad_s));
      }
      specs_.push_back({PoleMeasure::kFrequency, config.max_frequency_rad_s, 1.0});
    }
    if (specs_.empty()) {
      throw InputError(pre + "set at least one of min_decay, min_damping, max_frequency_rad_s");
    }
    if (config.poles < 1) {
      throw InputError(fmt::format("{}poles must be >= 1 (got {})", pre, config.poles));
    }
  }

  std::string kind() const override { return "poles"; }
  int pieces_per_model() const override {
    return config_.poles * static_cast<int>(specs_.size());
  }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    static const char* const kNames[] = {"decay", "damping", "frequency"};
    out.resize(models().size());
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(pieces_per_model());
      context.closed_loop(v.model, gradient);
      double best = -std::numeric_limits<double>::infinity();
      v.where.clear();
      for (std::size_t s = 0; s < specs_.size(); ++s) {
        const auto worst = goals_detail::pole_pieces(context, v.model, specs_[s], config_.poles,
                                                     gradient, v.pieces.data() + s * config_.poles);
        if (worst.found && worst.value > best) {
          best = worst.value;
          v.where = fmt::format("{}: pole {:.4g}{:+.4g}i 1/s",
                                kNames[static_cast<int>(specs_[s].measure)], worst.s.real(),
                                worst.s.imag());
        }
      }
      goals_detail::finish_value(v);
      v.frequency_hz = std::numeric_limits<double>::quiet_NaN();
    }
  }

 private:
  PolesGoalConfig config_;
  std::vector<goals_detail::PoleMeasureSpec> specs_;
};

}  // namespace

std::unique_ptr<Goal> make_poles_goal(const PolesGoalConfig& config,
                                      const Architecture& architecture) {
  return std::make_unique<PolesGoal>(config, architecture);
}

}  // namespace aerotune
