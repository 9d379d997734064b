#include "aerotune/sweep/sweep.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <memory>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/simulate.hpp"
#include "aerotune/lti/step_metrics.hpp"
#include "aerotune/sim/continuous_plants.hpp"
#include "aerotune/sim/manoeuvre_simulation.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/tune/soft_refinement.hpp"
#include "aerotune/tune/tune.hpp"

namespace aerotune {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct SweptAxis {
  int loop = -1;        // index into diagram().axes
  std::string name;
  int wn = -1;          // parameter index of its command filter's wn (Hz)
  double step_size = 0.0;  // the large step (command units)
  double start_hz = kNaN;
};

// t90 (s) of the unit command step from `command` to `output` of model m.
double step_t90(const Architecture& arch, int model, const std::string& command,
                const std::string& output, double horizon_s) {
  const StateSpace cl = arch.closed_loop(model, {command}, {output});
  const int steps = static_cast<int>(std::llround(horizon_s / arch.sample_time())) + 1;
  const SimulationResult r = step_response(cl, 0, steps);
  if (!r.y.allFinite()) return std::numeric_limits<double>::infinity();
  return step_metrics(r.t, r.y.col(0), 1.0).t90_s;
}

class SweepRunner {
 public:
  SweepRunner(const TuningSpec& spec, const SweepOptions& options, const SweepProgress& progress)
      : spec_(spec),
        options_(options),
        progress_(progress),
        best_(build_architecture(spec)),
        warm_(best_) {
    goals_ = make_spec_goals(spec_, best_);
    for (const SpecModel& m : spec_.models) models_.push_back(m.model.system);
    resolve_axes();
  }

  SweepResult run() {
    const Clock::time_point t0 = Clock::now();
    if (options_.together) {
      sweep(axes_);
    } else {
      for (SweptAxis& axis : axes_) {
        if (stopped_) break;
        sweep({axis});
      }
    }
    finish();
    result_.time_s = seconds_since(t0);
    return std::move(result_);
  }

 private:
  void resolve_axes() {
    const std::vector<AxisSpec>& loops = best_.diagram().axes;
    std::vector<std::string> names;
    for (const AxisSpec& l : loops) {
      if (!l.command_filter.empty()) names.push_back(l.name);
    }
    std::vector<std::string> wanted = options_.axes.empty() ? names : options_.axes;
    for (const std::string& name : wanted) {
      int loop = -1;
      for (std::size_t i = 0; i < loops.size(); ++i) {
        if (loops[i].name == name) loop = static_cast<int>(i);
      }
      if (loop < 0) {
        throw InputError(fmt::format("sweep: the spec has no axis '{}'{}", name,
                                     did_you_mean(name, names)));
      }
      SweptAxis axis;
      axis.loop = loop;
      axis.name = name;
      axis.wn = wn_parameter(loops[loop]);
      axis.start_hz = std::isnan(options_.from_hz) ? best_.parameter_values()[axis.wn]
                                                   : options_.from_hz;
      axis.step_size = has_angle(name) ? options_.step_deg * kPi / 180.0 : options_.rate_step;
      axes_.push_back(axis);
    }
  }

  int wn_parameter(const AxisSpec& loop) const {
    int block = -1;
    const Diagram& d = best_.diagram();
    for (std::size_t b = 0; b < d.blocks.size(); ++b) {
      if (d.blocks[b].block->name() == loop.command_filter) block = static_cast<int>(b);
    }
    for (int i = 0; block >= 0 && i < best_.num_parameters(); ++i) {
      const ParameterRef& ref = best_.parameter_ref(i);
      if (ref.block == block && best_.parameter(i).name == "wn") return i;
    }
    throw InputError(fmt::format("sweep: axis '{}' has no command filter with a wn parameter",
                                 loop.name));
  }

  // An angle axis steps in degrees; a rate-only one (the template's heave)
  // in its own units. Explicit architectures have no such table: angle.
  bool has_angle(const std::string& axis) const {
    if (!spec_.template_table) return true;
    for (const CascadedAxis& a : spec_.template_table->axes) {
      if (a.name == axis) return !a.angle.empty();
    }
    return true;
  }

  void sweep(std::vector<SweptAxis> axes) {
    const SweptAxis& lead = axes.front();
    const double nyquist_hz = 0.5 / best_.sample_time();
    const double to = std::isnan(options_.to_hz) ? 0.4 * nyquist_hz : options_.to_hz;
    std::string last_reason;
    const auto try_wn = [&](double wn, const std::string& phase) {
      if (stopped_) return false;
      const SweepStep& s = try_step(axes, wn - lead.start_hz, phase);
      if (!s.ok) last_reason = s.stopped_by;
      return s.ok;
    };
    // Inward no lower than half a step above 0 on every moved axis.
    double lowest_start = lead.start_hz;
    for (const SweptAxis& a : axes) lowest_start = std::min(lowest_start, a.start_hz);
    const double lowest = lead.start_hz - lowest_start + 0.5 * options_.step_hz;
    warm_ = best_;
    double first_bad = kNaN;
    const double good =
        search_limit(lead.start_hz, options_.step_hz, std::max(to, lead.start_hz),
                     std::min(lowest, lead.start_hz), options_.tolerance_hz, try_wn, &first_bad);
    for (const SweptAxis& axis : axes) {
      SweepAxisResult r;
      r.axis = axis.name;
      r.start_hz = axis.start_hz;
      const double offset = good - lead.start_hz;
      r.wn_hz = std::isnan(good) ? kNaN : axis.start_hz + offset;
      if (std::isnan(good)) {
        r.stopped_by = "first step: " + last_reason;
      } else if (std::isnan(first_bad)) {
        r.stopped_by = stopped_ ? "stopped" : "range";
      } else {
        r.stopped_by = last_reason;
      }
      for (const SweepStep& s : result_.steps) {
        if (s.ok && s.wn_hz == r.wn_hz && !s.axes.empty() && s.axes.front() == axis.name) {
          r.t90_s = 0.0;
          for (double t : s.t90_by_model_s) r.t90_s = std::max(r.t90_s, t);
          r.t90_reference_s = s.t90_reference_s;
          r.peak_actuator = s.peak_actuator;
        }
      }
      if (std::isnan(good)) {
        // Not moved: the axis stays at its start wn with the current design.
        Eigen::VectorXd values = best_.parameter_values();
        values[axis.wn] = axis.start_hz;
        best_.set_parameter_values(values);
      }
      result_.axes.push_back(r);
    }
  }

  // Moves every axis to its start + offset, re-tunes from the last feasible
  // design of this axis's search (warm start), and checks the goals and the
  // large step. Adopts the design when it is good.
  const SweepStep& try_step(const std::vector<SweptAxis>& axes, double offset,
                            const std::string& phase) {
    const Clock::time_point t0 = Clock::now();
    SweepStep s;
    s.phase = phase;
    s.wn_hz = axes.front().start_hz + offset;
    Architecture trial = warm_;
    Eigen::VectorXd values = trial.parameter_values();
    for (const SweptAxis& a : axes) {
      s.axes.push_back(a.name);
      values[a.wn] = a.start_hz + offset;
    }
    trial.set_parameter_values(values);

    TuneOptions tune_options = options_.tune;
    tune_options.progress = nullptr;
    const TuneResult tuned = tune(trial, goals_, tune_options, spec_.goal_context);
    trial.set_parameter_values(tuned.parameters);
    const TuneSummary& summary = tuned.summary;
    s.soft = summary.soft;
    s.hard = summary.hard;
    s.feasible = summary.feasible;
    s.evaluations = summary.evaluations;
    if (options_.second_phase && summary.feasible) {
      SoftRefinementOptions refine;
      refine.soft_tolerance = tune_options.soft_tolerance;
      refine.max_evaluations = options_.second_phase_evaluations;
      std::vector<const Goal*> goals;
      for (const auto& g : goals_) goals.push_back(g.get());
      const SoftRefinementResult r = refine_soft_goals(trial, goals, tuned.tunable_values,
                                                       tune_options, refine, spec_.goal_context);
      s.soft_sum_before = r.sum_before;
      s.soft_sum_after = r.sum_after;
      s.refined = r.improved;
      s.evaluations += r.evaluations;
      if (r.improved) {
        const std::vector<int> tunables = trial.tunable_parameters();
        trial.set_parameters(tunables, r.tunable_values);
        s.soft = r.worst_after;
        s.hard = r.hard_after;
      }
    }
    if (summary.worst_hard >= 0) {
      const GoalReport& w = summary.goals[summary.worst_hard];
      s.worst_goal = w.name;
      s.worst_model = w.model_name;
      s.worst_value = w.value;
    }

    const AxisSpec& lead = trial.diagram().axes[axes.front().loop];
    const double horizon = options_.simulation_s;
    s.t90_reference_s = step_t90(trial, 0, lead.command, lead.reference, horizon);
    for (int m = 0; m < trial.num_models(); ++m) {
      s.t90_by_model_s.push_back(step_t90(trial, m, lead.command, lead.controlled, horizon));
    }
    // The large step in the hybrid simulation (continuous plants, saturation
    // and anti-windup active), each moved axis, every model.
    const Architecture flown = with_continuous_plants(trial, models_);
    s.peak_actuator = 0.0;
    for (const SweptAxis& a : axes) {
      for (int m = 0; m < flown.num_models(); ++m) {
        const SimulationMetrics metrics =
            step_simulation_metrics(flown, m, a.name, a.step_size, horizon);
        for (const ActuatorMetrics& act : metrics.actuators) {
          const double f = act.use.peak_command_fraction;
          if (std::isfinite(f) && f > s.peak_actuator) {
            s.peak_actuator = f;
            s.peak_actuator_name = fmt::format("{} on {}", act.name, flown.model_name(m));
          }
        }
      }
    }

    if (!s.feasible) {
      s.stopped_by = fmt::format("goal {} on {}", s.worst_goal, s.worst_model);
    } else if (s.peak_actuator >= options_.actuator_limit) {
      s.stopped_by = "actuator";
    }
    s.ok = s.stopped_by.empty();
    if (s.feasible) warm_ = trial;
    if (s.ok) best_ = std::move(trial);
    s.time_s = seconds_since(t0);
    result_.steps.push_back(std::move(s));
    if (progress_ && !progress_(result_.steps.back())) stopped_ = true;
    return result_.steps.back();
  }

  // The final design's gains file, with every goal evaluated on it the way
  // `analyze --gains` will.
  void finish() {
    const GoalEvaluation e = evaluate_spec_goals(spec_, best_, goals_);
    result_.gains = tuned_gains_file(spec_, best_, options_.tune, e);
    result_.feasible = e.feasible;
  }

  const TuningSpec& spec_;
  const SweepOptions& options_;
  const SweepProgress& progress_;
  Architecture best_;  // the design at every swept axis's highest good wn so far
  Architecture warm_;  // the last feasible design of the current search (warm starts)
  std::vector<std::unique_ptr<Goal>> goals_;
  std::vector<StateSpace> models_;  // the spec's models as given (continuous for the hybrid run)
  std::vector<SweptAxis> axes_;
  SweepResult result_;
  bool stopped_ = false;
};

}  // namespace

void SweepOptions::validate() const {
  const auto positive = [](const char* name, double v) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw InputError(fmt::format("sweep options: {} = {} violates 0 < {} < inf", name, v, name));
    }
  };
  if (!std::isnan(from_hz)) positive("from_hz", from_hz);
  if (!std::isnan(to_hz)) positive("to_hz", to_hz);
  if (!std::isnan(from_hz) && !std::isnan(to_hz) && !(to_hz >= from_hz)) {
    throw InputError(fmt::format("sweep options: to_hz = {} violates to_hz >= from_hz = {}", to_hz,
                                 from_hz));
  }
  positive("step_hz", step_hz);
  positive("tolerance_hz", tolerance_hz);
  positive("step_deg", step_deg);
  positive("rate_step", rate_step);
  positive("actuator_limit", actuator_limit);
  positive("simulation_s", simulation_s);
  if (second_phase_evaluations < 2) {
    throw InputError(fmt::format(
        "sweep options: second_phase_evaluations = {} violates second_phase_evaluations >= 2",
        second_phase_evaluations));
  }
  std::string message;
  if (!aerotune::validate(tune, &message)) throw InputError(message);
}

SweepResult run_sweep(const TuningSpec& spec, const SweepOptions& options,
                      const SweepProgress& progress) {
  options.validate();
  SweepRunner runner(spec, options, progress);
  return runner.run();
}

}  // namespace aerotune
