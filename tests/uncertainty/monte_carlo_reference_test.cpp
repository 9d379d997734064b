// Monte Carlo on the reference design: each sample's numbers are those of
// an ordinary analysis of the spec on that sample alone (bit for bit, the
// way `analyze` computes them), and the blocked step response the analysis
// uses gives the metrics of the sample-by-sample recurrence.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "aerotune/io/gains_file.hpp"
#include "aerotune/lti/blocked_step.hpp"
#include "aerotune/lti/simulate.hpp"
#include "aerotune/lti/step_metrics.hpp"
#include "aerotune/uncertainty/monte_carlo.hpp"
#include "io/io_test_helpers.hpp"
#include "support/reference_problem.hpp"
#include "uncertainty/standalone_analysis.hpp"

namespace aerotune {
namespace {

using testing::read;
using testing::source;

Eigen::VectorXd reference_gains(const TuningSpec& spec) {
  Architecture arch = build_architecture(spec);
  const std::string gains = source("tests/fixtures/tune/r50.gains.yaml");
  apply_gains(load_gains_file(gains), gains, arch);
  return arch.parameter_values();
}

// The reference spec on one model: the nominal model at `values`, written
// as a sample file of it under the nominal model's name.
TuningSpec spec_on_sample(const TuningSpec& spec, const Eigen::VectorXd& values) {
  const auto& ps = spec.models[0].model.parametric->parameters();
  std::string entries;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    entries += fmt::format("{}{}: {}", i ? ", " : "", ps[i].name, values[static_cast<int>(i)]);
  }
  const std::string model = std::filesystem::temp_directory_path().string() + "/aerotune-mc-r50.yaml";
  std::ofstream(model) << "format: aerotune-model/1\nname: s\nsample_of: {file: "
                       << source("models/r50-hover.yaml") << ", values: {" << entries << "}}\n";
  std::string text = read(source("specs/r50-inner-loop.yaml"));
  const std::size_t from = text.find("  - {name: nominal");
  const std::size_t to = text.find("\narchitecture:");
  text.replace(from, to - from, "  - {name: nominal, file: " + model + "}\n");
  TuningSpec one = parse_tuning_spec(text, source("specs/r50-inner-loop.yaml"));
  std::filesystem::remove(model);
  return one;
}

TEST(MonteCarloReference, EachSampleIsTheOrdinaryAnalysisOfItsModel) {
  const TuningSpec& spec = testing::reference_spec();
  const Eigen::VectorXd gains = reference_gains(spec);
  MonteCarloOptions o;
  o.samples = 3;
  o.seed = 5;
  o.threads = 1;
  const MonteCarloResult r = run_monte_carlo(spec, gains, o);
  ASSERT_EQ(r.samples.size(), 3u);  // only the nominal model is uncertain
  for (const MonteCarloSample& s : r.samples) {
    const TuningSpec one = spec_on_sample(spec, s.values);
    const ArchitectureAnalysis a = testing::expect_goals_of_standalone_analysis(one, gains, s);
    ASSERT_EQ(a.loops.size(), r.points.size());
    for (std::size_t p = 0; p < r.points.size(); ++p) {
      EXPECT_EQ(s.disk_margin[p], a.loops[p].margins.disk.alpha) << r.points[p];
      EXPECT_EQ(s.gain_margin_db[p], a.loops[p].margins.classical.gain_margin_db) << r.points[p];
      EXPECT_EQ(s.phase_margin_deg[p], a.loops[p].margins.classical.phase_margin_deg) << r.points[p];
    }
    ASSERT_EQ(a.steps.size(), r.axes.size());
    for (std::size_t i = 0; i < r.axes.size(); ++i) {
      EXPECT_EQ(s.t90_s[i], a.steps[i].metrics.t90_s) << r.axes[i];
      EXPECT_EQ(s.overshoot_pct[i], a.steps[i].metrics.overshoot_pct) << r.axes[i];
      EXPECT_EQ(s.peak_actuator[i], a.steps[i].metrics.peak_actuator) << r.axes[i];
    }
  }
}

// The analysis' step metrics come from the blocked response (A^L per block
// of L samples); the recurrence x_{k+1} = A x_k + b u gives the same
// samples to rounding. Both are the closed loop's samples at k Ts: the
// metrics describe the sampled response (crossings interpolated linearly
// between samples), not the continuous plant between them.
TEST(MonteCarloReference, BlockedStepMetricsAreTheRecurrences) {
  const TuningSpec& spec = testing::reference_spec();
  const Eigen::VectorXd gains = reference_gains(spec);
  Eigen::VectorXd sample(spec.models[0].model.parametric->num_parameters());
  for (int i = 0; i < sample.size(); ++i) sample[i] = spec.models[0].model.parametric->parameters()[i].value;
  const auto& ps = spec.models[0].model.parametric->parameters();
  for (int i = 0; i < sample.size(); ++i) {
    if (ps[i].name == "Lb" || ps[i].name == "Ma") sample[i] *= 0.85;
    if (ps[i].name == "tau_f") sample[i] *= 1.15;
  }
  const AnalysisOptions options = analysis_options(spec);
  const int steps = static_cast<int>(std::llround(options.step_horizon_s / spec.diagram.sample_time)) + 1;
  const auto near = [](double x, double y) {
    return (std::isinf(x) && x == y) || std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(y));
  };
  int compared = 0;
  for (const bool nominal : {true, false}) {
    const TuningSpec sampled = nominal ? spec : spec_on_sample(spec, sample);
    Architecture arch = build_architecture(sampled);
    arch.set_parameter_values(gains);
    for (const AxisSpec& axis : sampled.diagram.axes) {
      const StateSpace cl = arch.closed_loop(0, {axis.command}, {axis.controlled, axis.actuator});
      const BlockedStep blocked(cl.a(), steps, 2);
      const Eigen::MatrixXd y = blocked.response(cl.b().col(0), cl.c(), cl.d().col(0), 1.0);
      const SimulationResult r = simulate(cl, Eigen::MatrixXd::Ones(steps, 1));
      EXPECT_LT((y - r.y).cwiseAbs().maxCoeff(), 1e-12 * r.y.cwiseAbs().maxCoeff()) << axis.name;
      const StepMetrics fast = step_metrics(r.t, y.col(0), y.col(1), 1.0);
      const StepMetrics slow = step_metrics(r.t, r.y.col(0), r.y.col(1), 1.0);
      EXPECT_TRUE(near(fast.t90_s, slow.t90_s)) << axis.name << " " << fast.t90_s << " " << slow.t90_s;
      EXPECT_TRUE(near(fast.overshoot_pct, slow.overshoot_pct)) << axis.name;
      EXPECT_TRUE(near(fast.settling_time_s, slow.settling_time_s)) << axis.name;
      EXPECT_TRUE(near(fast.peak_actuator, slow.peak_actuator)) << axis.name;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 8);
}

}  // namespace
}  // namespace aerotune
