// The sweep on a roll loop whose actuator limit is known in closed form
// (tests/fixtures/sweep/roll-only.yaml): it stops for the actuator at the
// wn where A wn / (2 e) = 1, and the final gains carry that wn.
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/sweep/sweep.hpp"

namespace aerotune {
namespace {

std::string source(const std::string& rel) { return std::string(AEROTUNE_SOURCE_DIR) + "/" + rel; }

TEST(Sweep, StopsWhereTheLargeStepSaturatesTheActuator) {
  const TuningSpec spec = load_tuning_spec(source("tests/fixtures/sweep/roll-only.yaml"));
  SweepOptions o;
  o.step_hz = 0.2;
  o.tolerance_hz = 0.01;
  o.simulation_s = 3.0;
  o.tune = spec.tuning;
  int progress_calls = 0;
  const SweepResult r = run_sweep(spec, o, [&](const SweepStep&) {
    ++progress_calls;
    return true;
  });
  const double a = 30.0 * M_PI / 180.0;
  const double limit_hz = 2.0 * std::exp(1.0) / a / (2.0 * M_PI);  // 1.652 Hz
  ASSERT_EQ(r.axes.size(), 1u);
  const SweepAxisResult& roll = r.axes[0];
  EXPECT_EQ(roll.axis, "roll");
  EXPECT_EQ(roll.stopped_by, "actuator");
  // The feedback's share of the command (kP times the lag error) lowers the
  // limit by a few per cent; it can never raise it.
  EXPECT_LE(roll.wn_hz, limit_hz * 1.005) << roll.wn_hz;
  EXPECT_GE(roll.wn_hz, limit_hz * 0.95) << roll.wn_hz;
  EXPECT_LT(roll.peak_actuator, 1.0);
  EXPECT_GT(roll.peak_actuator, 0.95);
  // Steps 1.0, 1.2, 1.4, 1.6 good, 1.8 bad, then bisection to 0.01 Hz.
  ASSERT_GE(r.steps.size(), 5u);
  EXPECT_EQ(r.steps[4].phase, "step");
  EXPECT_NEAR(r.steps[4].wn_hz, 1.8, 1e-12);
  EXPECT_FALSE(r.steps[4].ok);
  EXPECT_GE(r.steps[4].peak_actuator, 1.0);
  EXPECT_EQ(progress_calls, static_cast<int>(r.steps.size()));
  double lowest_bad = 1e9;
  for (const SweepStep& s : r.steps) {
    EXPECT_TRUE(s.feasible);  // only the actuator stops this loop
    // The reference's t90 is the critically damped filter's, 3.8897 / wn.
    EXPECT_NEAR(s.t90_reference_s, 3.8897 / (2 * M_PI * s.wn_hz), 0.006) << s.wn_hz;
    if (!s.ok) lowest_bad = std::min(lowest_bad, s.wn_hz);
  }
  EXPECT_LE(lowest_bad - roll.wn_hz, 0.01 + 1e-12);
  // The final gains hold the highest good wn.
  bool found = false;
  for (const auto& [name, value] : r.gains.parameters) {
    if (name == "roll.wn") {
      EXPECT_EQ(value, roll.wn_hz);
      found = true;
    }
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(r.feasible);
}

// Started past the limit, the sweep steps inward and finds the same limit.
TEST(Sweep, StartPastTheLimitFindsItInward) {
  const TuningSpec spec = load_tuning_spec(source("tests/fixtures/sweep/roll-only.yaml"));
  SweepOptions o;
  o.from_hz = 2.0;
  o.step_hz = 0.2;
  o.tolerance_hz = 0.01;
  o.simulation_s = 3.0;
  o.tune = spec.tuning;
  const SweepResult r = run_sweep(spec, o);
  const double limit_hz = 2.0 * std::exp(1.0) / (30.0 * M_PI / 180.0) / (2.0 * M_PI);
  ASSERT_EQ(r.axes.size(), 1u);
  EXPECT_EQ(r.axes[0].stopped_by, "actuator");
  EXPECT_LE(r.axes[0].wn_hz, limit_hz * 1.005);
  EXPECT_GE(r.axes[0].wn_hz, limit_hz * 0.95);
  ASSERT_GE(r.steps.size(), 3u);
  EXPECT_EQ(r.steps[1].phase, "inward");
  EXPECT_NEAR(r.steps[1].wn_hz, 1.8, 1e-12);
  EXPECT_TRUE(r.feasible);
}

TEST(Sweep, UnknownAxisAndBadOptions) {
  const TuningSpec spec = load_tuning_spec(source("tests/fixtures/sweep/roll-only.yaml"));
  SweepOptions o;
  o.axes = {"rol"};
  try {
    run_sweep(spec, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'roll'"), std::string::npos) << e.what();
  }
  o.axes.clear();
  o.step_hz = 0.0;
  EXPECT_THROW(run_sweep(spec, o), InputError);
}

}  // namespace
}  // namespace aerotune
