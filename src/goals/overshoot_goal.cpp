#include "aerotune/goals/overshoot_goal.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "goals/pieces.hpp"
#include "goals/step_peaks.hpp"

namespace aerotune {

namespace {

class OvershootGoal final : public Goal {
 public:
  OvershootGoal(const OvershootGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "overshoot" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config) {
    const std::string pre = location_prefix(config.common.location) + "overshoot: ";
    axes_ = resolve_axes(
        config.axes, architecture, config.common.location,
        [](const AxisSpec& l) { return !l.command.empty() && !l.controlled.empty(); },
        "command and controlled variable");
    for (int a : axes_) {
      const AxisSpec& axis = architecture.diagram().axes[a];
      inputs_.push_back(axis.command);
      outputs_.push_back(axis.controlled);
      names_.push_back(axis.name);
    }
    if (!(config.max_percent > 0.0) || !std::isfinite(config.max_percent)) {
      throw InputError(fmt::format("{}max_percent must be > 0 (got {})", pre, config.max_percent));
    }
    const double ts = architecture.sample_time();
    if (!(config.horizon_s >= ts) || !std::isfinite(config.horizon_s)) {
      throw InputError(fmt::format("{}horizon_s must be at least one sample, {} s (got {})", pre, ts,
                                   config.horizon_s));
    }
    if (config.peaks < 1) throw InputError(fmt::format("{}peaks must be >= 1 (got {})", pre, config.peaks));
    steps_ = static_cast<int>(std::lround(config.horizon_s / ts));
  }

  std::string kind() const override { return "overshoot"; }
  int pieces_per_model() const override { return config_.peaks * static_cast<int>(axes_.size()); }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    std::vector<int> handles(axes_.size());
    for (std::size_t l = 0; l < axes_.size(); ++l) {
      handles[l] = context.time_request({inputs_[l]}, {outputs_[l]}, steps_);
    }
    const int np = context.num_tunables();
    const double scale = 100.0 / config_.max_percent;
    out.resize(models().size());
    Eigen::MatrixXd sample_gradients;
    Eigen::VectorXd final_gradient;
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(pieces_per_model());
      context.closed_loop(v.model, gradient);
      double best = -std::numeric_limits<double>::infinity();
      for (std::size_t l = 0; l < axes_.size(); ++l) {
        const int input = context.time_inputs(handles[l])[0];
        const int row = context.time_outputs(handles[l])[0];
        const StepSimulation& sim = context.step(v.model, input);
        const Eigen::RowVectorXd y = sim.y.row(row).head(steps_ + 1);
        if (!y.allFinite()) {  // the closed loop diverges: every piece of this axis
          GoalPiece* pieces = v.pieces.data() + l * config_.peaks;
          goals_detail::set_diverged(pieces, config_.peaks, np);
          best = pieces[0].value;
          v.where = names_[l] + ": the step response diverges";
          continue;
        }
        std::vector<int> samples = goals_detail::peak_samples(y, config_.peaks, false);
        double y_inf = 0.0;
        bool steady = context.step_final_value(v.model, input, row, y_inf, gradient ? &final_gradient : nullptr);
        int final_sample = -1;
        if (!steady || !(y_inf > 0.0)) {
          // No steady state (or a non-positive one): the last sample stands for it.
          final_sample = steps_;
          y_inf = y(steps_);
        }
        if (!(y_inf > 0.0)) {
          for (int i = 0; i < config_.peaks; ++i) goals_detail::set_inactive(v.pieces[l * config_.peaks + i], np);
          continue;
        }
        std::vector<int> asked = samples;
        if (final_sample >= 0) asked.push_back(final_sample);
        if (gradient && !asked.empty()) {
          context.step_sample_gradients(v.model, input, row, asked, sample_gradients);
          if (final_sample >= 0) final_gradient = sample_gradients.col(static_cast<Eigen::Index>(samples.size()));
        }
        GoalPiece* pieces = v.pieces.data() + l * config_.peaks;
        goals_detail::fill_top_pieces(
            config_.peaks, np, static_cast<int>(samples.size()), gradient, pieces,
            [&](int i) { return (y(samples[i]) / y_inf - 1.0) * scale; },
            [&](int i, Eigen::VectorXd& g) {
              const double yk = y(samples[i]);
              g = (sample_gradients.col(i) * y_inf - final_gradient * yk) * (scale / (y_inf * y_inf));
            });
        if (!samples.empty() && pieces[0].value > best) {
          best = pieces[0].value;
          v.where = fmt::format("{}: {:.3g} % at t = {:.3g} s", names_[l], pieces[0].value * config_.max_percent,
                                samples[0] * context.sample_time());
        }
      }
      goals_detail::finish_value(v);
      v.frequency_hz = std::numeric_limits<double>::quiet_NaN();
    }
  }

 private:
  OvershootGoalConfig config_;
  std::vector<int> axes_;
  std::vector<std::string> inputs_, outputs_, names_;
  int steps_ = 0;
};

}  // namespace

std::unique_ptr<Goal> make_overshoot_goal(const OvershootGoalConfig& config,
                                          const Architecture& architecture) {
  return std::make_unique<OvershootGoal>(config, architecture);
}

}  // namespace aerotune
