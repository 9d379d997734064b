#include "aerotune/goals/actuator_use_goal.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "goals/pieces.hpp"
#include "goals/step_peaks.hpp"

namespace aerotune {

namespace {

class ActuatorUseGoal final : public Goal {
 public:
  ActuatorUseGoal(const ActuatorUseGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "actuator_use" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config) {
    const std::string pre = location_prefix(config.common.location) + "actuator_use: ";
    axes_ = resolve_axes(
        config.axes, architecture, config.common.location,
        [](const AxisSpec& l) { return !l.command.empty() && !l.actuator.empty(); },
        "command and actuator");
    if (!config.signals.empty() && config.signals.size() != axes_.size()) {
      throw InputError(fmt::format("{}{} signals given for {} axes (one per axis, in order)", pre,
                                   config.signals.size(), axes_.size()));
    }
    for (std::size_t i = 0; i < axes_.size(); ++i) {
      const AxisSpec& axis = architecture.diagram().axes[axes_[i]];
      inputs_.push_back(axis.command);
      outputs_.push_back(config.signals.empty() ? axis.actuator : config.signals[i]);
      names_.push_back(axis.name);
    }
    check_signals(outputs_, architecture, config.common.location);
    if (!std::isfinite(config.step_size) || config.step_size == 0.0) {
      throw InputError(fmt::format("{}step_size must be finite and nonzero (got {})", pre, config.step_size));
    }
    if (!(config.fraction > 0.0) || !std::isfinite(config.fraction)) {
      throw InputError(fmt::format("{}fraction must be > 0 (got {})", pre, config.fraction));
    }
    if (!(config.actuator_lower < config.actuator_upper) || !std::isfinite(config.actuator_lower) ||
        !std::isfinite(config.actuator_upper)) {
      throw InputError(fmt::format("{}actuator range needs finite lower < upper (got [{}, {}])", pre,
                                   config.actuator_lower, config.actuator_upper));
    }
    const double ts = architecture.sample_time();
    if (!(config.horizon_s >= ts) || !std::isfinite(config.horizon_s)) {
      throw InputError(fmt::format("{}horizon_s must be at least one sample, {} s (got {})", pre, ts,
                                   config.horizon_s));
    }
    if (!std::isnan(config.max_total_variation) &&
        !(config.max_total_variation > 0.0 && std::isfinite(config.max_total_variation))) {
      throw InputError(fmt::format("{}max_total_variation must be > 0 (got {})", pre,
                                   config.max_total_variation));
    }
    if (config.peaks < 1) throw InputError(fmt::format("{}peaks must be >= 1 (got {})", pre, config.peaks));
    steps_ = static_cast<int>(std::lround(config.horizon_s / ts));
    limit_ = config.fraction * 0.5 * (config.actuator_upper - config.actuator_lower);
  }

  std::string kind() const override { return "actuator_use"; }
  bool has_tv() const { return !std::isnan(config_.max_total_variation); }
  int per_axis() const { return config_.peaks + (has_tv() ? 1 : 0); }
  int pieces_per_model() const override { return per_axis() * static_cast<int>(axes_.size()); }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    std::vector<int> handles(axes_.size());
    for (std::size_t l = 0; l < axes_.size(); ++l) {
      handles[l] = context.time_request({inputs_[l]}, {outputs_[l]}, steps_);
    }
    const int np = context.num_tunables();
    const double step = std::abs(config_.step_size);
    out.resize(models().size());
    std::vector<int> samples;
    Eigen::MatrixXd sample_gradients;
    std::vector<OutputWeights> terms(1);
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(pieces_per_model());
      context.closed_loop(v.model, gradient);
      double best = -1.0;
      for (std::size_t l = 0; l < axes_.size(); ++l) {
        const int input = context.time_inputs(handles[l])[0];
        const int row = context.time_outputs(handles[l])[0];
        const StepSimulation& sim = context.step(v.model, input);
        const Eigen::RowVectorXd y = sim.y.row(row).head(steps_ + 1);
        if (!y.allFinite()) {  // the closed loop diverges: every piece of this axis
          GoalPiece* pieces = v.pieces.data() + l * per_axis();
          goals_detail::set_diverged(pieces, per_axis(), np);
          best = pieces[0].value;
          v.where = names_[l] + ": the step response diverges";
          continue;
        }
        GoalPiece* pieces = v.pieces.data() + l * per_axis();
        goals_detail::fill_absolute_peak_pieces(context, v.model, input, row, y, config_.peaks,
                                                step / limit_, gradient, pieces, samples,
                                                sample_gradients);
        if (!samples.empty() && pieces[0].value > best) {
          best = pieces[0].value;
          v.where = fmt::format("{} at t = {:.3g} s", names_[l], samples[0] * context.sample_time());
        }
        if (!has_tv()) continue;
        // TV = |step| sum_k |y[k+1] - y[k]|: weights w_k = s_{k-1} - s_k, s_k = sign(dy_k).
        GoalPiece& piece = pieces[config_.peaks];
        double tv = 0.0;
        Eigen::VectorXd w = Eigen::VectorXd::Zero(steps_ + 1);
        for (int k = 0; k < steps_; ++k) {
          const double dy = y(k + 1) - y(k);
          tv += std::abs(dy);
          const double s = dy > 0 ? 1.0 : (dy < 0 ? -1.0 : 0.0);
          w(k + 1) += s;
          w(k) -= s;
        }
        const double tv_scale = step / config_.max_total_variation;
        piece.value = tv * tv_scale;
        piece.active = true;
        piece.gradient.setZero(np);
        if (gradient) {
          terms[0].row = row;
          terms[0].weights = w * tv_scale;
          context.step_functional_gradient(v.model, input, terms, piece.gradient);
        }
        if (piece.value > best) {
          best = piece.value;
          v.where = fmt::format("{}: total variation", names_[l]);
        }
      }
      goals_detail::finish_value(v);
      v.frequency_hz = std::numeric_limits<double>::quiet_NaN();
    }
  }

 private:
  ActuatorUseGoalConfig config_;
  std::vector<int> axes_;
  std::vector<std::string> inputs_, outputs_, names_;
  int steps_ = 0;
  double limit_ = 1.0;
};

}  // namespace

std::unique_ptr<Goal> make_actuator_use_goal(const ActuatorUseGoalConfig& config,
                                             const Architecture& architecture) {
  return std::make_unique<ActuatorUseGoal>(config, architecture);
}

}  // namespace aerotune
