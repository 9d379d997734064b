// Bound profiles: straight lines in (log f, dB), flat beyond the ends, steps.
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/bound_profile.hpp"

namespace aerotune {
namespace {

TEST(BoundProfile, InterpolatesOnLogFrequency) {
  const BoundProfile b({{0.1, -10.0}, {1.0, -3.0}, {10.0, 0.0}});
  EXPECT_DOUBLE_EQ(b.gain_db(0.01), -10.0);  // flat below the first point
  EXPECT_DOUBLE_EQ(b.gain_db(100.0), 0.0);   // flat above the last
  EXPECT_NEAR(b.gain_db(std::sqrt(0.1)), -6.5, 1e-12);  // half-way in log f
  EXPECT_NEAR(b.gain_db(std::pow(10.0, 0.25)), -2.25, 1e-12);
  EXPECT_DOUBLE_EQ(b.gain_db(1.0), -3.0);
  EXPECT_NEAR(b.gain_at_rad_s(2 * M_PI * 1.0), std::pow(10.0, -3.0 / 20.0), 1e-14);
  EXPECT_EQ(b.num_segments(), 4);
}

TEST(BoundProfile, StepTakesTheLowerSideAtItsFrequency) {
  const BoundProfile b = BoundProfile::low_frequency_step(5.0, -21.2, 0.05);
  EXPECT_DOUBLE_EQ(b.gain_db(0.01), -21.2);
  EXPECT_DOUBLE_EQ(b.gain_db(0.05), -21.2);  // "at and below"
  EXPECT_DOUBLE_EQ(b.gain_db(0.05 * (1 + 1e-12)), 5.0);
  EXPECT_DOUBLE_EQ(b.gain_db(40.0), 5.0);
  ASSERT_EQ(b.breakpoints_hz().size(), 1u);
  EXPECT_DOUBLE_EQ(b.segment_gain_db(0, 0.05), -21.2);  // one-sided values
  EXPECT_DOUBLE_EQ(b.segment_gain_db(1, 0.05), 5.0);
  // A step up then a ramp: segment formulas continue to the segment ends.
  const BoundProfile r({{1.0, -6.0}, {1.0, -2.0}, {10.0, 0.0}});
  EXPECT_DOUBLE_EQ(r.gain_db(1.0), -6.0);
  EXPECT_NEAR(r.segment_gain_db(1, 1.0), -2.0, 1e-14);
  EXPECT_NEAR(r.gain_db(std::sqrt(10.0)), -1.0, 1e-12);
  // A low bound above the peak bound: the tighter one holds.
  EXPECT_DOUBLE_EQ(BoundProfile::low_frequency_step(3.0, 6.0, 1.0).gain_db(0.5), 3.0);
}

std::string error_of(const std::vector<BoundPoint>& points) {
  try {
    BoundProfile b(points, "spec.yaml:7: goals[2].bound");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BoundProfile, BadPointsAreNamed) {
  EXPECT_EQ(error_of({}), "spec.yaml:7: goals[2].bound: needs at least one (Hz, dB) point");
  EXPECT_EQ(error_of({{1.0, 0.0}, {0.5, 1.0}}),
            "spec.yaml:7: goals[2].bound: point 2: frequencies must not decrease (0.5 Hz follows 1 Hz)");
  EXPECT_EQ(error_of({{1.0, 0.0}, {1.0, 1.0}, {1.0, 2.0}}),
            "spec.yaml:7: goals[2].bound: point 3: at most two points (a step) at 1 Hz");
  EXPECT_EQ(error_of({{0.0, 0.0}}),
            "spec.yaml:7: goals[2].bound: point 1: frequency must be a finite value > 0 Hz (got 0)");
  EXPECT_EQ(error_of({{1.0, NAN}}),
            "spec.yaml:7: goals[2].bound: point 1: gain must be finite dB (got nan)");
}

}  // namespace
}  // namespace aerotune
