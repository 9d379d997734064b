#include "aerotune/architecture/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "aerotune/core/constants.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/blocked_step.hpp"
#include "aerotune/lti/loop_poles.hpp"
#include "aerotune/lti/simulate.hpp"

#include <memory>

namespace aerotune {

namespace {

// unstable_poles_of_channel(cl, 0, {0, 1}) with the eigenvectors from the
// loop's small determinant; a pole whose whole eigenvectors it cannot give
// (outside the loop, or not found) counts as seen.
std::vector<Pole> unstable_poles_seen(const LoopPoles& loop, const std::vector<Pole>& poles,
                                      const StateSpace& cl) {
  std::vector<Pole> seen;
  Eigen::VectorXcd right, left;
  for (const Pole& p : poles) {
    if (std::abs(p.value) < 1.0) continue;
    if (loop.eigenvectors(p.value, right, left) != LoopPoles::Eigenvectors::kLoop ||
        channel_sees_pole(right, left, cl, 0, {0, 1})) {
      seen.push_back(p);
    }
  }
  return seen;
}

// simulate(cl, a constant step) with A applied in the loop's reduced form.
SimulationResult simulate_step(const LoopPoles& loop, const StateSpace& cl, int steps, double size) {
  SimulationResult r;
  r.t = Eigen::VectorXd::LinSpaced(steps, 0.0, static_cast<double>(steps - 1)) * cl.sample_time();
  r.y.resize(steps, cl.num_outputs());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(cl.num_states()), next;
  const Eigen::VectorXd bu = cl.b().col(0) * size;
  for (int k = 0; k < steps; ++k) {
    r.y.row(k).noalias() = (cl.c() * x + cl.d().col(0) * size).transpose();
    loop.apply(x, next);
    next += bu;
    x.swap(next);
  }
  return r;
}

// A reduced form exact to rounding simulates the step; else the dense A.
constexpr double kSimulationResidual = 1e-12;

}  // namespace

ArchitectureAnalysis analyze_architecture(const Architecture& arch, const AnalysisOptions& options) {
  return analyze_architecture(arch, options, nullptr);
}

ArchitectureAnalysis analyze_architecture(const Architecture& arch, const AnalysisOptions& options,
                                          const ClosedLoopFrequencyResponse* plant_source) {
  if (options.grid_rad_s.size() < 2) throw InputError("analysis: the frequency grid needs >= 2 points");
  if (!(options.step_horizon_s > 0)) throw InputError("analysis: step_horizon_s must be > 0");
  if (!std::isfinite(options.min_decay) || options.min_decay < 0.0) {
    throw InputError(fmt::format("analysis: min_decay = {} 1/s must be finite and >= 0", options.min_decay));
  }
  const Diagram& d = arch.diagram();
  const double ts = arch.sample_time();
  ArchitectureAnalysis out;

  // Poles of the whole closed loop (any input/output selection has the same
  // A): around a large plant by the loop's small determinant, with the
  // dense QR iteration where that cannot be used.
  std::vector<std::unique_ptr<LoopPoles>> loop_poles(arch.num_models());
  for (int m = 0; m < arch.num_models(); ++m) {
    const std::vector<std::string> none;
    const StateSpace cl = arch.closed_loop(m, none, none);
    ModelAnalysis ma;
    ma.model = m;
    const StateSpace& plant = arch.plant(m).realization();
    auto structured = plant.num_states() >= LoopPoles::kWorthwhileStates
                          ? std::make_unique<LoopPoles>(plant)
                          : nullptr;
    Eigen::VectorXcd values;
    if (structured && structured->worthwhile() &&
        structured->set_loop(cl.a(), cl.num_states() - plant.num_states()) &&
        structured->eigenvalues(values)) {
      ma.poles = poles_from_eigenvalues(values, ts);
      loop_poles[m] = std::move(structured);
    } else {
      ma.poles = poles(cl);
    }
    ma.spectral_radius = spectral_radius(ma.poles);
    ma.min_decay_rate = -spectral_abscissa(ma.poles, ts);
    ma.stable = is_stable(ma.poles, ts, options.min_decay);
    out.models.push_back(std::move(ma));
  }
  // Margins and step metrics describe a stable loop.
  const auto unstable_note = [&](int m) {
    return fmt::format("the closed loop of model '{}' is unstable (largest |z| = {:.6g})",
                       arch.model_name(m), out.models[m].spectral_radius);
  };
  const auto unstable = [&](int m) { return !(out.models[m].spectral_radius < 1.0); };

  // Loop at a time at each analysis point: S_ii from the joint injection,
  // L = 1/S - 1.
  if (!d.analysis_points.empty()) {
    const bool shared = plant_source != nullptr && plant_source->num_models() == arch.num_models() &&
                        plant_source->grid() == options.grid_rad_s;
    ClosedLoopFrequencyResponse fr =
        shared ? ClosedLoopFrequencyResponse(*plant_source, d.analysis_points, d.analysis_points)
               : ClosedLoopFrequencyResponse(arch, d.analysis_points, d.analysis_points,
                                             options.grid_rad_s);
    std::vector<Eigen::MatrixXcd> s;
    const double nyquist = kPi / ts;
    // Every point's S_ii of every model on the grid at once (only those
    // entries): the margin search of each (point, model) reads it, and
    // evaluates only its refinements.
    const std::vector<double>& grid = fr.grid();
    const int points = static_cast<int>(d.analysis_points.size());
    std::vector<std::pair<int, int>> diagonal;
    for (int i = 0; i < points; ++i) diagonal.emplace_back(i, i);
    Eigen::MatrixXcd on_grid;  // (k, i + m * points)
    fr.evaluate_entries_on_grid(diagonal, on_grid);
    for (std::size_t i = 0; i < d.analysis_points.size(); ++i) {
      for (int m = 0; m < arch.num_models(); ++m) {
        LoopAnalysis la;
        la.point = d.analysis_points[i];
        la.model = m;
        if (unstable(m)) {
          la.valid = false;
          la.note = unstable_note(m) + ": margins do not apply";
          out.loops.push_back(std::move(la));
          continue;
        }
        const LoopTransfer loop = [&](double w) -> std::complex<double> {
          // DC: z = 1 is a pole of every integrator; L is unbounded there.
          if (w <= 1e-12 * nyquist) return {std::numeric_limits<double>::infinity(), 0.0};
          const auto at = std::lower_bound(grid.begin(), grid.end(), w);
          if (at != grid.end() && *at == w) {
            return 1.0 / on_grid(at - grid.begin(), static_cast<int>(i) + m * points) - 1.0;
          }
          fr.evaluate_at(std::min(w, nyquist), s);
          return 1.0 / s[m](static_cast<int>(i), static_cast<int>(i)) - 1.0;
        };
        la.margins = compute_loop_margins(loop, options.grid_rad_s, ts, options.margins);
        out.loops.push_back(std::move(la));
      }
    }
  }

  // Command steps.
  const int steps = static_cast<int>(std::llround(options.step_horizon_s / ts)) + 1;
  // Every axis's closed loop has the same A: its powers are formed once.
  std::vector<std::unique_ptr<BlockedStep>> blocked(arch.num_models());
  for (const AxisSpec& axis : d.axes) {
    if (axis.command.empty()) continue;
    for (int m = 0; m < arch.num_models(); ++m) {
      const StateSpace cl = arch.closed_loop(m, {axis.command}, {axis.controlled, axis.actuator});
      StepAnalysis sa;
      sa.axis = axis.name;
      sa.model = m;
      const std::vector<Pole> seen = !unstable(m) ? std::vector<Pole>{}
                                     : loop_poles[m] ? unstable_poles_seen(*loop_poles[m], out.models[m].poles, cl)
                                                     : unstable_poles_of_channel(cl, 0, {0, 1});
      if (!seen.empty()) {
        out.models[m].unstable_axes.push_back(axis.name);
        sa.valid = false;
        double largest = 0.0;
        for (const Pole& p : seen) largest = std::max(largest, std::abs(p.value));
        sa.note = fmt::format("the step response diverges: {} unstable pole(s) seen, largest |z| = {:.6g}",
                              seen.size(), largest);
        out.steps.push_back(std::move(sa));
        continue;
      }
      const bool reduced = loop_poles[m] && loop_poles[m]->structure_residual() <= kSimulationResidual;
      SimulationResult r;
      if (reduced) {
        r = simulate_step(*loop_poles[m], cl, steps, options.step_size);
      } else {
        if (!blocked[m] || blocked[m]->a().size() != cl.a().size() ||
            blocked[m]->a().cwiseNotEqual(cl.a()).any()) {
          blocked[m] = std::make_unique<BlockedStep>(cl.a(), steps, cl.num_outputs());
        }
        r.t = Eigen::VectorXd::LinSpaced(steps, 0.0, static_cast<double>(steps - 1)) * ts;
        r.y = blocked[m]->response(cl.b().col(0), cl.c(), cl.d().col(0), options.step_size);
      }
      if (!r.y.allFinite()) {  // an unstable pole the modal test could not separate
        sa.valid = false;
        sa.note = unstable_note(m) + ": the step response diverges";
        out.steps.push_back(std::move(sa));
        continue;
      }
      sa.metrics = step_metrics(r.t, r.y.col(0), r.y.col(1), options.step_size);
      out.steps.push_back(std::move(sa));
    }
  }
  return out;
}

}  // namespace aerotune
