// Monte Carlo analysis: the samples are the seeded draws, each sample's
// numbers are those of an ordinary analysis of that model, the result does
// not depend on the thread count, an unstable sample is counted, and the
// percentiles are numpy's.
#include "aerotune/uncertainty/monte_carlo.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "aerotune/core/error.hpp"
#include "io/io_test_helpers.hpp"
#include "uncertainty/standalone_analysis.hpp"

namespace aerotune {
namespace {

using testing::error_of;
using testing::read;
using testing::source;

const std::string kSpec = "tests/fixtures/uncertainty/uncertain-climb-spec.yaml";

MonteCarloOptions options(int samples, int threads) {
  MonteCarloOptions o;
  o.samples = samples;
  o.seed = 11;
  o.threads = threads;
  return o;
}

TEST(MonteCarlo, SamplesAreTheDrawsAndEachIsAnOrdinaryAnalysis) {
  const TuningSpec spec = load_tuning_spec(source(kSpec));
  const Eigen::VectorXd gains = build_architecture(spec).parameter_values();
  const MonteCarloResult r = run_monte_carlo(spec, gains, options(6, 1));
  ASSERT_EQ(r.samples.size(), 6u);
  const auto& ps = spec.models[0].model.parametric->parameters();
  for (int k = 0; k < 6; ++k) {
    const MonteCarloSample& s = r.samples[k];
    EXPECT_EQ(s.index, k + 1);
    EXPECT_EQ(s.values, sample_parameter_values(ps, 11, k + 1));
    // The same model written as a sample file, analysed as any spec is.
    const std::string dir = std::filesystem::temp_directory_path().string();
    const std::string model = dir + "/aerotune-mc-sample.yaml";
    std::ofstream(model) << "format: aerotune-model/1\nname: s\nsample_of: {file: "
                         << source("tests/fixtures/uncertainty/uncertain-climb.yaml")
                         << ", values: {pole: " << fmt::format("{}", s.values[0])
                         << ", gain: " << fmt::format("{}", s.values[1]) << "}}\n";
    std::string text = read(source(kSpec));
    const std::string from = "file: uncertain-climb.yaml";
    text.replace(text.find(from), from.size(), "file: " + model);
    const TuningSpec one = parse_tuning_spec(text, source(kSpec));
    const ArchitectureAnalysis a = testing::expect_goals_of_standalone_analysis(one, gains, s);
    EXPECT_EQ(s.stable, a.models[0].stable);
    EXPECT_EQ(s.disk_margin[0], a.loops[0].margins.disk.alpha);
    EXPECT_EQ(s.t90_s[0], a.steps[0].metrics.t90_s);
    std::filesystem::remove(model);
  }
}

TEST(MonteCarlo, SameResultOnAnyThreadCount) {
  const TuningSpec spec = load_tuning_spec(source(kSpec));
  const Eigen::VectorXd gains = build_architecture(spec).parameter_values();
  const MonteCarloResult one = run_monte_carlo(spec, gains, options(24, 1));
  const MonteCarloResult two = run_monte_carlo(spec, gains, options(24, 2));
  const MonteCarloResult five = run_monte_carlo(spec, gains, options(24, 5));
  EXPECT_EQ(two.threads, 2);
  for (const MonteCarloResult* other : {&two, &five}) {
    ASSERT_EQ(other->samples.size(), one.samples.size());
    for (std::size_t s = 0; s < one.samples.size(); ++s) {
      EXPECT_EQ(other->samples[s].values, one.samples[s].values);
      EXPECT_EQ(other->samples[s].goal_values, one.samples[s].goal_values);
      EXPECT_EQ(other->samples[s].phase_margin_deg, one.samples[s].phase_margin_deg);
      EXPECT_EQ(other->samples[s].overshoot_pct, one.samples[s].overshoot_pct);
    }
    EXPECT_EQ(other->worst_sample, one.worst_sample);
    EXPECT_EQ(other->goals[0].share_met, one.goals[0].share_met);
  }
}

TEST(MonteCarlo, AnUnstableSampleIsCountedNotAnError) {
  // The DC gain may change sign: then the loop's feedback is positive.
  const std::string dir = std::filesystem::temp_directory_path().string();
  std::string model = read(source("tests/fixtures/uncertainty/uncertain-climb.yaml"));
  const std::string from = "range: [1.0, 4.0]";
  model.replace(model.find(from), from.size(), "range: [-2.0, 4.0]");
  std::ofstream(dir + "/uncertain-climb.yaml") << model;
  std::ofstream(dir + "/spec.yaml") << read(source(kSpec));
  const TuningSpec spec = load_tuning_spec(dir + "/spec.yaml");
  const Eigen::VectorXd gains = build_architecture(spec).parameter_values();
  const MonteCarloResult r = run_monte_carlo(spec, gains, options(40, 2));
  int negative = 0, unstable = 0;
  for (const MonteCarloSample& s : r.samples) {
    negative += s.values[1] < 0.0 ? 1 : 0;
    unstable += s.stable ? 0 : 1;
    if (!s.stable) {
      EXPECT_TRUE(std::isnan(s.disk_margin[0]));  // no margin for an unstable loop
      EXPECT_GT(s.worst_hard, 1.0);
    }
  }
  EXPECT_GT(negative, 0);
  EXPECT_EQ(r.unstable, unstable);
  EXPECT_GE(unstable, negative);  // every sign-flipped sample is unstable
  const MonteCarloGoal& stability = r.goals.back();
  EXPECT_EQ(stability.kind, "stability");
  EXPECT_EQ(stability.applied - stability.met, unstable);
  EXPECT_EQ(r.disk_margin[0].count, 40 - unstable);
  std::filesystem::remove(dir + "/uncertain-climb.yaml");
  std::filesystem::remove(dir + "/spec.yaml");
}

TEST(MonteCarlo, PercentilesAreNumpysLinearOnes) {
  // numpy.percentile(range(1, 102), [1, 5, 50, 95, 99]) = [2, 6, 51, 96, 100];
  // of [0, 10]: 0.1, 0.5, 5, 9.5, 9.9 (NaN left out).
  std::vector<double> v;
  for (int i = 101; i >= 1; --i) v.push_back(i);
  const Distribution d = distribution_of(v);
  EXPECT_EQ(d.count, 101);
  EXPECT_EQ(d.min, 1.0);
  EXPECT_EQ(d.p1, 2.0);
  EXPECT_EQ(d.p5, 6.0);
  EXPECT_EQ(d.p50, 51.0);
  EXPECT_EQ(d.p95, 96.0);
  EXPECT_EQ(d.p99, 100.0);
  EXPECT_EQ(d.max, 101.0);
  const Distribution e = distribution_of({10.0, std::nan(""), 0.0});
  EXPECT_EQ(e.count, 2);
  EXPECT_DOUBLE_EQ(e.p1, 0.1);
  EXPECT_DOUBLE_EQ(e.p5, 0.5);
  EXPECT_DOUBLE_EQ(e.p50, 5.0);
  EXPECT_DOUBLE_EQ(e.p95, 9.5);
  EXPECT_DOUBLE_EQ(e.p99, 9.9);
  EXPECT_TRUE(std::isnan(distribution_of({}).p50));
}

TEST(MonteCarlo, ASpecWithoutUncertaintyIsBadInput) {
  const TuningSpec spec = load_tuning_spec(source("tests/fixtures/tune/heave-only.yaml"));
  const std::string message = error_of(
      [&] { run_monte_carlo(spec, build_architecture(spec).parameter_values(), options(3, 1)); });
  EXPECT_NE(message.find("no model of the spec has uncertain parameters"), std::string::npos)
      << message;
}

}  // namespace
}  // namespace aerotune
