// One full evaluation of the reference spec's goals (tuning-problem.md,
// "The reference spec, exactly") on the reference architecture around the
// three R-50 models, with and without gradients, and each goal alone.
// Counters: work per evaluation (grid sweeps, single-frequency evaluations,
// derivative evaluations, closed loops, simulations, adjoint passes).
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "support/reference_problem.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/goals/goal_factory.hpp"

namespace aerotune {
namespace {

// Stabilising gains of the reference architecture (every model stable,
// disk margins met) with a moderate feedforward.
void set_start_point(Architecture& arch) {
  const auto set = [&](const std::string& name, double v) {
    arch.set_parameter(arch.parameter_index(name), v);
  };
  for (const std::string ax : {"roll", "pitch", "yaw"}) {
    set(ax + ".kP", 1.0);
    set(ax + ".kI", 0.3);
    set(ax + ".kD", 0.1);
  }
  set("heave.kP", 0.5);
  set("heave.kI", 0.3);
  for (const std::string ax : {"roll", "pitch", "yaw", "heave"}) {
    set(ax + ".a", 0.5);
    set(ax + ".b", 0.3);
    set(ax + ".c", 0.2);
  }
}

std::vector<std::unique_ptr<Goal>> reference_goals(const Architecture& arch) {
  std::vector<std::unique_ptr<Goal>> goals;
  goals.push_back(make_goal(MarginsGoalConfig{}, arch));  // 6 dB / 45 deg, disk
  SensitivityGoalConfig s;
  s.peak_db = 5.0;
  s.low_db = -21.2;
  s.low_frequency_hz = 0.05;
  goals.push_back(make_goal(s, arch));
  GainGoalConfig g;  // every axis's feedforward filter
  g.bound_db = 29.5;
  goals.push_back(make_goal(g, arch));
  goals.push_back(make_goal(FeedforwardAuthorityGoalConfig{}, arch));  // 1-unit step, 0.3
  goals.push_back(make_goal(StepTrackingGoalConfig{}, arch));          // 3 s, soft
  goals.push_back(make_goal(StabilityGoalConfig{}, arch));             // decay 0.01 1/s
  return goals;
}

void report(benchmark::State& state, const GoalContextStats& before, const GoalContextStats& after) {
  const double n = static_cast<double>(state.iterations());
  state.counters["sweeps"] = (after.grid_sweeps - before.grid_sweeps) / n;
  state.counters["points"] = (after.point_evaluations - before.point_evaluations) / n;
  state.counters["derivs"] = (after.derivative_evaluations - before.derivative_evaluations) / n;
  state.counters["loops"] = (after.closed_loops - before.closed_loops) / n;
  state.counters["sims"] = (after.simulations - before.simulations) / n;
  state.counters["adjoints"] = (after.adjoint_passes - before.adjoint_passes) / n;
}

// range(0): 0 values only, 1 with gradients; range(1): -1 every goal, else that goal alone.
void BM_ReferenceGoals(benchmark::State& state) {
  Architecture arch = testing::reference_architecture();
  set_start_point(arch);
  const auto goals = reference_goals(arch);
  const bool gradient = state.range(0) != 0;
  const int only = static_cast<int>(state.range(1));
  GoalContext context(arch);
  std::vector<GoalValue> out;
  // Warm up: registers every request and allocates the caches.
  context.prepare();
  for (const auto& g : goals) g->evaluate(context, gradient, out);
  const GoalContextStats before = context.stats();
  for (auto _ : state) {
    context.prepare();
    for (std::size_t i = 0; i < goals.size(); ++i) {
      if (only >= 0 && static_cast<int>(i) != only) continue;
      goals[i]->evaluate(context, gradient, out);
    }
    benchmark::DoNotOptimize(out.data());
  }
  report(state, before, context.stats());
  state.SetLabel(only >= 0 ? goals[only]->kind() : std::string("all reference goals"));
}
BENCHMARK(BM_ReferenceGoals)
    ->ArgsProduct({{0, 1}, {-1, 0, 1, 2, 3, 4, 5}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
