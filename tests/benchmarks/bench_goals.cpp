// One full evaluation of the reference spec's goals (tuning-problem.md,
// "The reference spec, exactly") on the reference architecture around the
// three R-50 models, with and without gradients, and each goal alone.
// Counters: work per evaluation (grid sweeps, single-frequency evaluations,
// derivative evaluations, closed loops, simulations, adjoint passes).
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

#include "support/diagram_builders.hpp"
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

// The library's goal kinds on the reference architecture, each alone:
// range(0) gradients, range(1) 0 actuator_use (1-unit step, with its total
// variation), 1 overshoot, 2 variance (every command to every actuator),
// 3 controller_poles (the feedforward filters' poles), 4 the vector gain
// goal from every command to every actuator (exact H-infinity norm),
// 5 rejection (a disturbance at dlat to every controlled variable),
// 6 tracking (every axis), 7 min_loop_gain, 8 max_loop_gain, 9 loop_shape
// (every analysis point).
void BM_LibraryGoals(benchmark::State& state) {
  Architecture arch = testing::reference_architecture();
  set_start_point(arch);
  const std::vector<std::string> commands = {"roll.cmd", "pitch.cmd", "yaw.cmd", "heave.cmd"};
  const std::vector<std::string> actuators = {"dlat", "dlon", "dped", "dcol"};
  std::unique_ptr<Goal> goal;
  switch (state.range(1)) {
    case 0: {
      ActuatorUseGoalConfig c;
      c.max_total_variation = 10.0;
      goal = make_goal(c, arch);
      break;
    }
    case 1: goal = make_goal(OvershootGoalConfig{}, arch); break;
    case 2: {
      VarianceGoalConfig c;
      c.inputs = commands;
      c.outputs = actuators;
      goal = make_goal(c, arch);
      break;
    }
    case 3: {
      ControllerPolesGoalConfig c;
      c.min_damping = 0.3;
      goal = make_goal(c, arch);
      break;
    }
    case 4: {
      GainGoalConfig c;
      c.inputs = commands;
      c.outputs = actuators;
      goal = make_goal(c, arch);
      break;
    }
    case 5: {
      RejectionGoalConfig c;
      c.disturbance = "dlat";
      c.profile = {{0.1, -20.0}, {2.0, 0.0}};
      goal = make_goal(c, arch);
      break;
    }
    case 6: goal = make_goal(TrackingGoalConfig{}, arch); break;
    case 7: {
      MinLoopGainGoalConfig c;
      c.profile = {{0.01, 40.0}, {1.0, 0.0}};
      goal = make_goal(c, arch);
      break;
    }
    case 8: {
      MaxLoopGainGoalConfig c;
      c.profile = {{5.0, 0.0}, {50.0, -20.0}};
      goal = make_goal(c, arch);
      break;
    }
    default: {
      LoopShapeGoalConfig c;
      c.profile = {{0.1, 20.0}, {10.0, -20.0}};
      goal = make_goal(c, arch);
      break;
    }
  }
  const bool gradient = state.range(0) != 0;
  GoalContext context(arch);
  std::vector<GoalValue> out;
  context.prepare();
  goal->evaluate(context, gradient, out);
  const GoalContextStats before = context.stats();
  for (auto _ : state) {
    context.prepare();
    goal->evaluate(context, gradient, out);
    benchmark::DoNotOptimize(out.data());
  }
  report(state, before, context.stats());
  state.SetLabel(goal->kind());
}
BENCHMARK(BM_LibraryGoals)
    ->ArgsProduct({{0, 1}, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}})
    ->Unit(benchmark::kMillisecond);

// The vector gain goal on a 10 x 10 transfer matrix against a SISO one, on
// one architecture: a random stable 20-state plant with ten w, u inputs
// and ten z, y outputs under static output feedback (a 10 x 10 matrix_gain,
// 100 tunables), the default 400-point grid. range(0) gradients, range(1)
// the transfer's size n (n inputs w1..wn to n outputs z1..zn).
void BM_GainMimo(benchmark::State& state) {
  const int nx = 20, n = 10;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd a(nx, nx), b(nx, 2 * n), c(2 * n, nx);
  for (int i = 0; i < nx; ++i) for (int j = 0; j < nx; ++j) a(i, j) = nd(rng);
  for (int i = 0; i < nx; ++i) for (int j = 0; j < 2 * n; ++j) b(i, j) = nd(rng);
  for (int i = 0; i < 2 * n; ++i) for (int j = 0; j < nx; ++j) c(i, j) = nd(rng);
  // Continuous and stable: shift the spectrum left of -0.5.
  const double abscissa = a.eigenvalues().real().maxCoeff();
  a -= (abscissa + 0.5) * Eigen::MatrixXd::Identity(nx, nx);
  const StateSpace plant(a, b, c, Eigen::MatrixXd::Zero(2 * n, 2 * n));
  Architecture arch = testing::static_output_feedback(plant, n, n, n, n, 0.01, 0.0);
  for (int i = 0; i < arch.num_parameters(); ++i) arch.set_parameter(i, 0.01 * nd(rng));
  const int size = static_cast<int>(state.range(1));
  GainGoalConfig g;
  for (int i = 1; i <= size; ++i) {
    g.inputs.push_back("w" + std::to_string(i));
    g.outputs.push_back("z" + std::to_string(i));
  }
  const auto goal = make_goal(g, arch);
  const bool gradient = state.range(0) != 0;
  GoalContextOptions options;
  options.grid.points = 400;
  GoalContext context(arch, options);
  std::vector<GoalValue> out;
  context.prepare();
  goal->evaluate(context, gradient, out);
  for (auto _ : state) {
    context.prepare();
    goal->evaluate(context, gradient, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(std::to_string(size) + " x " + std::to_string(size));
}
BENCHMARK(BM_GainMimo)->ArgsProduct({{0, 1}, {1, 10}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
