#include "aerotune/goals/feedforward_authority_goal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "goals/pieces.hpp"
#include "goals/step_peaks.hpp"

namespace aerotune {

namespace {

class FeedforwardAuthorityGoal final : public Goal {
 public:
  FeedforwardAuthorityGoal(const FeedforwardAuthorityGoalConfig& config,
                           const Architecture& architecture)
      : Goal(config.common.name.empty() ? "feedforward_authority" : config.common.name,
             config.common.hard, resolve_models(config.common, architecture)),
        config_(config) {
    const std::string pre = location_prefix(config.common.location) + "feedforward_authority: ";
    loops_ = resolve_axes(
        config.axes, architecture, config.common.location,
        [](const AxisSpec& l) { return !l.command.empty() && !l.feedforward_output.empty(); },
        "command and feedforward output");
    for (int l : loops_) {
      const AxisSpec& loop = architecture.diagram().axes[l];
      inputs_.push_back(loop.command);
      outputs_.push_back(loop.feedforward_output);
      names_.push_back(loop.name);
    }
    if (!std::isfinite(config.step_size) || config.step_size == 0.0) {
      throw InputError(fmt::format("{}step_size must be finite and nonzero (got {})", pre,
                                   config.step_size));
    }
    if (!(config.fraction > 0.0) || !std::isfinite(config.fraction)) {
      throw InputError(fmt::format("{}fraction must be > 0 (got {})", pre, config.fraction));
    }
    if (!(config.actuator_lower < config.actuator_upper) || !std::isfinite(config.actuator_lower) ||
        !std::isfinite(config.actuator_upper)) {
      throw InputError(fmt::format("{}actuator range needs finite lower < upper (got [{}, {}])",
                                   pre, config.actuator_lower, config.actuator_upper));
    }
    const double ts = architecture.sample_time();
    if (!(config.horizon_s >= ts) || !std::isfinite(config.horizon_s)) {
      throw InputError(fmt::format("{}horizon_s must be at least one sample, {} s (got {})", pre,
                                   ts, config.horizon_s));
    }
    if (config.peaks < 1) {
      throw InputError(fmt::format("{}peaks must be >= 1 (got {})", pre, config.peaks));
    }
    steps_ = static_cast<int>(std::lround(config.horizon_s / ts));
    limit_ = config.fraction * 0.5 * (config.actuator_upper - config.actuator_lower);
  }

  std::string kind() const override { return "feedforward_authority"; }
  int per_loop() const { return config_.peaks + (config_.include_final_value ? 1 : 0); }
  int pieces_per_model() const override { return per_loop() * static_cast<int>(loops_.size()); }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    // One request per loop: loop l's step is read at its own output only.
    std::vector<int> handles(loops_.size());
    for (std::size_t l = 0; l < loops_.size(); ++l) {
      handles[l] = context.time_request({inputs_[l]}, {outputs_[l]}, steps_);
    }
    const int np = context.num_tunables();
    const double scale = std::abs(config_.step_size) / limit_;
    out.resize(models().size());
    std::vector<int> samples;
    Eigen::MatrixXd sample_gradients;
    Eigen::VectorXd final_gradient;
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(pieces_per_model());
      context.closed_loop(v.model, gradient);
      double best = -1.0;
      std::string best_where;
      for (std::size_t l = 0; l < loops_.size(); ++l) {
        const int input = context.time_inputs(handles[l])[0];
        const int row = context.time_outputs(handles[l])[0];
        const StepSimulation& sim = context.step(v.model, input);
        const auto y = sim.y.row(row).head(steps_ + 1);
        if (!y.allFinite()) {  // the closed loop diverges: every piece of this axis
          GoalPiece* pieces = v.pieces.data() + l * per_loop();
          goals_detail::set_diverged(pieces, per_loop(), np);
          best = pieces[0].value;
          best_where = names_[l] + ": the step response diverges";
          continue;
        }
        GoalPiece* pieces = v.pieces.data() + l * per_loop();
        goals_detail::fill_absolute_peak_pieces(context, v.model, input, row, y, config_.peaks,
                                                scale, gradient, pieces, samples,
                                                sample_gradients);
        // Largest first: the first piece is this axis's worst peak.
        if (!samples.empty() && pieces[0].value > best) {
          best = pieces[0].value;
          best_where = fmt::format("{} at t = {:.3g} s", names_[l], samples[0] * context.sample_time());
        }
        if (config_.include_final_value) {
          GoalPiece& piece = pieces[config_.peaks];
          double y_inf = 0.0;
          if (context.step_final_value(v.model, input, row, y_inf,
                                       gradient ? &final_gradient : nullptr)) {
            piece.value = std::abs(y_inf) * scale;
            piece.active = true;
            piece.gradient.setZero(np);
            if (gradient && y_inf != 0.0) piece.gradient = final_gradient * (y_inf > 0 ? scale : -scale);
            if (piece.value > best) {
              best = piece.value;
              best_where = fmt::format("{} in steady state", names_[l]);
            }
          } else {
            goals_detail::set_inactive(piece, np);
          }
        }
      }
      goals_detail::finish_value(v);
      v.where = best_where;
      v.frequency_hz = std::numeric_limits<double>::quiet_NaN();
    }
  }

 private:
  FeedforwardAuthorityGoalConfig config_;
  std::vector<int> loops_;
  std::vector<std::string> inputs_, outputs_, names_;
  int steps_ = 0;
  double limit_ = 1.0;
};

}  // namespace

std::unique_ptr<Goal> make_feedforward_authority_goal(const FeedforwardAuthorityGoalConfig& config,
                                                      const Architecture& architecture) {
  return std::make_unique<FeedforwardAuthorityGoal>(config, architecture);
}

}  // namespace aerotune
