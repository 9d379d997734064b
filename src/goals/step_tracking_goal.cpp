#include "aerotune/goals/step_tracking_goal.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "goals/pieces.hpp"

namespace aerotune {

namespace {

class StepTrackingGoal final : public Goal {
 public:
  StepTrackingGoal(const StepTrackingGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "step_tracking" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config) {
    const std::string pre = location_prefix(config.common.location) + "step_tracking: ";
    loops_ = resolve_axes(
        config.axes, architecture, config.common.location,
        [](const AxisSpec& l) {
          return !l.command.empty() && !l.controlled.empty() && !l.reference.empty();
        },
        "command, controlled variable and reference");
    for (int l : loops_) {
      const AxisSpec& loop = architecture.diagram().axes[l];
      inputs_.push_back(loop.command);
      outputs_.push_back(loop.controlled);
      outputs_.push_back(loop.reference);
      names_.push_back(loop.name);
    }
    const double ts = architecture.sample_time();
    if (!(config.horizon_s >= ts) || !std::isfinite(config.horizon_s)) {
      throw InputError(fmt::format("{}horizon_s must be at least one sample, {} s (got {})", pre,
                                   ts, config.horizon_s));
    }
    if (!(config.target_gap > 0.0) || !std::isfinite(config.target_gap)) {
      throw InputError(fmt::format("{}target_gap must be > 0 (got {})", pre, config.target_gap));
    }
    steps_ = static_cast<int>(std::lround(config.horizon_s / ts));
  }

  std::string kind() const override { return "step_tracking"; }
  int pieces_per_model() const override { return static_cast<int>(loops_.size()); }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    // One request per loop: loop l's step is read at its own outputs only.
    std::vector<int> handles(loops_.size());
    for (std::size_t l = 0; l < loops_.size(); ++l) {
      handles[l] =
          context.time_request({inputs_[l]}, {outputs_[2 * l], outputs_[2 * l + 1]}, steps_);
    }
    const int np = context.num_tunables();
    out.resize(models().size());
    std::vector<OutputWeights> terms(2);
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(pieces_per_model());
      context.closed_loop(v.model, gradient);
      double best = -1.0;
      for (std::size_t l = 0; l < loops_.size(); ++l) {
        const int input = context.time_inputs(handles[l])[0];
        const int row_y = context.time_outputs(handles[l])[0];
        const int row_r = context.time_outputs(handles[l])[1];
        const StepSimulation& sim = context.step(v.model, input);
        const auto y = sim.y.row(row_y).head(steps_ + 1);
        const auto r = sim.y.row(row_r).head(steps_ + 1);
        GoalPiece& piece = v.pieces[l];
        const double e2 = (y - r).squaredNorm();
        const double d2 = (1.0 - r.array()).matrix().squaredNorm();
        if (!std::isfinite(e2) || !std::isfinite(d2)) {  // the closed loop diverges
          goals_detail::set_not_finite(piece, np);
          best = piece.value;
          v.where = names_[l] + ": the step response diverges";
          continue;
        }
        piece.active = true;
        piece.gradient.setZero(np);
        if (!(d2 > 0.0)) {
          throw NumericalError(fmt::format(
              "step_tracking: the reference of axis '{}' equals the step over the whole horizon "
              "(||1 - y_ref|| = 0); the gap is undefined",
              names_[l]));
        }
        const double e = std::sqrt(e2), d = std::sqrt(d2);
        piece.value = e / d / config_.target_gap;
        if (piece.value > best) {
          best = piece.value;
          v.where = names_[l];
        }
        if (!gradient || !(e > 0.0)) continue;
        // J = e / (d T): dJ/dy_k = (y_k - r_k) / (e d T);
        // dJ/dr_k = -(y_k - r_k) / (e d T) + e (1 - r_k) / (d^3 T).
        const double t = config_.target_gap;
        terms[0].row = row_y;
        terms[0].weights = (y - r).transpose() / (e * d * t);
        terms[1].row = row_r;
        terms[1].weights = -terms[0].weights + ((1.0 - r.array()) * (e / (d2 * d * t))).matrix().transpose();
        context.step_functional_gradient(v.model, input, terms, piece.gradient);
      }
      goals_detail::finish_value(v);
      v.frequency_hz = std::numeric_limits<double>::quiet_NaN();
    }
  }

 private:
  StepTrackingGoalConfig config_;
  std::vector<int> loops_;
  std::vector<std::string> inputs_, outputs_, names_;
  int steps_ = 0;
};

}  // namespace

std::unique_ptr<Goal> make_step_tracking_goal(const StepTrackingGoalConfig& config,
                                              const Architecture& architecture) {
  return std::make_unique<StepTrackingGoal>(config, architecture);
}

}  // namespace aerotune
