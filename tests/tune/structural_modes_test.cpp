// The reference problem on a plant with twenty lightly damped structural
// modes (12-40 Hz, zeta 0.02, driven by dlat and dlon, seen on p and q),
// strong enough that the spec's start gains make the closed loop unstable:
// the analysis reports the unstable axes instead of failing, and the tune
// stabilises the start before it looks at the other goals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/io/model_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"
#include "support/reference_problem.hpp"
#include "support/structural_modes.hpp"

namespace aerotune {
namespace {

TuningSpec spec_with_structural_modes(double coupling) {
  TuningSpec spec = testing::reference_spec();
  testing::StructuralModes modes;
  modes.coupling = coupling;
  for (SpecModel& m : spec.models) m.model.system = testing::with_structural_modes(m.model.system, modes);
  return spec;
}

// A mode's peak in p/dlat is coupling / (2 zeta): 0.5 puts twenty peaks of
// 12.5 rad/s per unit stick across the rate loop's roll-off, against the
// rigid body's few rad/s.
constexpr double kCoupling = 0.5;

TEST(StructuralModes, TheStartIsUnstableAndAnalysedNotRejected) {
  const TuningSpec spec = spec_with_structural_modes(kCoupling);
  const Architecture architecture = build_architecture(spec);
  const ArchitectureAnalysis a = analyze_architecture(architecture, analysis_options(spec));
  ASSERT_EQ(a.models.size(), 3u);
  const ModelAnalysis& nominal = a.models[0];
  EXPECT_FALSE(nominal.stable);
  EXPECT_GE(nominal.spectral_radius, 1.0);
  ASSERT_FALSE(nominal.poles.empty());
  double largest = 0.0;
  for (const Pole& p : nominal.poles) largest = std::max(largest, std::abs(p.value));
  EXPECT_DOUBLE_EQ(largest, nominal.spectral_radius);
  // The modes act on roll and pitch only: those are the axes reported.
  for (const std::string& axis : nominal.unstable_axes) {
    EXPECT_TRUE(axis == "roll" || axis == "pitch") << axis;
  }
  EXPECT_FALSE(nominal.unstable_axes.empty());
  for (const LoopAnalysis& l : a.loops) {
    if (l.model != 0) continue;
    EXPECT_FALSE(l.valid) << l.point;
    EXPECT_FALSE(l.note.empty()) << l.point;
  }
  for (const StepAnalysis& s : a.steps) {
    if (s.model != 0) continue;
    const bool sees = std::find(nominal.unstable_axes.begin(), nominal.unstable_axes.end(),
                                s.axis) != nominal.unstable_axes.end();
    EXPECT_EQ(s.valid, !sees) << s.axis;
  }
}

TEST(StructuralModes, TheTuneStabilisesTheStartFirst) {
  const TuningSpec spec = spec_with_structural_modes(kCoupling);
  Architecture architecture = build_architecture(spec);
  const auto goals = make_spec_goals(spec, architecture);
  TuneOptions options = spec.tuning;
  options.starts = 1;
  options.threads = 1;
  const TuneResult r = tune(architecture, goals, options, spec.goal_context);
  ASSERT_EQ(r.summary.starts.size(), 1u);
  const StartSummary& s = r.summary.starts[0];
  EXPECT_EQ(s.message.rfind("stabilised first in ", 0), 0u) << s.message;
  EXPECT_TRUE(std::isfinite(r.summary.soft)) << s.message;
  // The result's closed loop is stable on every model, by the analysis's
  // own eigenvalues (not the tune's).
  for (int p = 0; p < architecture.num_parameters(); ++p) architecture.set_parameter(p, r.parameters(p));
  const ArchitectureAnalysis a = analyze_architecture(architecture, analysis_options(spec));
  for (const ModelAnalysis& m : a.models) {
    EXPECT_TRUE(m.stable) << "model " << m.model << ": spectral radius " << m.spectral_radius;
    EXPECT_TRUE(m.unstable_axes.empty());
  }
}

// The benchmark plants (bench_tune, bench_large_model): the orders they are
// named by, and a model file that reads back to the same system exactly.
TEST(StructuralModes, TheBenchmarkPlantsHaveTheirOrder) {
  for (const int states : {14, 54, 114, 314}) {
    const TuningSpec spec = testing::spec_with_states(testing::reference_spec(), states);
    for (const SpecModel& m : spec.models) EXPECT_EQ(m.model.system.num_states(), states) << m.name;
  }
  const testing::StructuralModes large = testing::structural_modes_for_states(2000);
  EXPECT_EQ(large.count, 993);
  EXPECT_DOUBLE_EQ(large.coupling * large.count, 0.2 * 20.0);
}

TEST(StructuralModes, TheModelFileReadsBackExactly) {
  const StateSpace sys = testing::spec_with_states(testing::reference_spec(), 54).models[0].model.system;
  const Model m = parse_model(testing::model_file_text(sys, "r50-54", "a test"), "r50-54.yaml");
  EXPECT_EQ(m.name, "r50-54");
  EXPECT_EQ(m.system.sample_time(), sys.sample_time());
  EXPECT_EQ(m.system.a(), sys.a());
  EXPECT_EQ(m.system.b(), sys.b());
  EXPECT_EQ(m.system.c(), sys.c());
  EXPECT_EQ(m.system.d(), sys.d());
  ASSERT_EQ(m.system.states().size(), sys.states().size());
  for (std::size_t i = 0; i < sys.states().size(); ++i) {
    EXPECT_EQ(m.system.states()[i].name, sys.states()[i].name);
    EXPECT_EQ(m.system.states()[i].unit, sys.states()[i].unit);
  }
  for (std::size_t i = 0; i < sys.outputs().size(); ++i) {
    EXPECT_EQ(m.system.outputs()[i].name, sys.outputs()[i].name);
  }
}

// Around a plant large enough for the closed-loop poles from the loop's
// small determinant (lti/loop_poles.hpp), the tune is still the same to
// the last bit on one thread and on two.
TEST(StructuralModes, ALargePlantsTuneDoesNotDependOnTheThreadCount) {
  const TuningSpec spec = testing::spec_with_states(testing::reference_spec(), 164);
  const Architecture architecture = build_architecture(spec);
  const auto goals = make_spec_goals(spec, architecture);
  TuneOptions options = spec.tuning;
  options.starts = 3;
  options.seed = 1;
  options.max_evaluations = 12;
  options.threads = 1;
  const TuneResult one = tune(architecture, goals, options, spec.goal_context);
  options.threads = 2;
  const TuneResult two = tune(architecture, goals, options, spec.goal_context);
  ASSERT_EQ(one.parameters.size(), two.parameters.size());
  for (Eigen::Index i = 0; i < one.parameters.size(); ++i) EXPECT_EQ(one.parameters(i), two.parameters(i)) << i;
  EXPECT_EQ(one.summary.soft, two.summary.soft);
  EXPECT_EQ(one.summary.hard, two.summary.hard);
  EXPECT_EQ(one.summary.evaluations, two.summary.evaluations);
}

}  // namespace
}  // namespace aerotune
