// The "a tuned R-50 loop": the roll loop of the reference spec
// (specs/r50-inner-loop.yaml, 14-state R-50 hover model, command filter,
// PID, notch, every other axis closed), estimated from relay records.
#include <gtest/gtest.h>

#include <string>

#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "ident/coverage_check.hpp"
#include "ident/test_systems.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

// A hand-tuned roll loop as well: the spec's start values leave the
// roll loop far too slow to settle in a relay record (a 0.06 1/s mode, 95 %
// overshoot). So: start values, with roll kP 6, kI 10, kD 0.8 (settles in
// 2.3 s, 9 % overshoot, GM 14 dB / PM 66 deg at dlat, nominal model).
StateSpace spec_roll_loop() {
  Architecture arch = build_architecture(
      testing::reference_spec());
  arch.set_parameter(arch.parameter_index("roll.kP"), 6.0);
  arch.set_parameter(arch.parameter_index("roll.kI"), 10.0);
  arch.set_parameter(arch.parameter_index("roll.kD"), 0.8);
  return arch.closed_loop(0, {"roll.cmd"}, {"phi"});  // model 0: nominal
}

// N = 300 (3 s), n = 61 (up to 62.8 rad/s: the limit cycles at 5 and 9
// rad/s and their odd harmonics), relay d = 0.5, eps = 0.1.
testing::Scenario spec_scenario() {
  return {"R-50 spec roll loop", spec_roll_loop(), 300, 61, 0.5, 0.1};
}

TEST(FsfEstimate, SpecRollLoopSettlesWithinN) {
  // The FSF model is an FIR of length N: check the loop nearly is one. The
  // lateral-velocity coupling (Lv, Yv) leaves a slow tail; it stays inside
  // 0.5 % of the final value from 3 s to 30 s.
  const Eigen::VectorXd step = testing::true_step(spec_roll_loop(), 3000);
  EXPECT_LT((step.tail(2700).array() - 1.0).abs().maxCoeff(), 0.005);
  EXPECT_GT((step.head(300).array() - 1.0).abs().maxCoeff(), 0.05);  // it did move
}

// Same noise as the other loops (white 0.01 rad; AR(1) 0.02, pole 0.9),
// limit cycles of 0.2-0.4 rad.
// The roll loop with the tuner's own gains (tests/fixtures/tune/r50.gains.yaml,
// written by `aerotune tune specs/r50-inner-loop.yaml`). Its slowest mode
// (0.034 1/s, the stability goal's active pole) leaves a small tail beyond
// N = 300, and its limit cycle's odd harmonics reach higher than the
// hand-tuned loop's: n = 101, and the thresholds of the other R-50 roll loop
// (fsf_estimate_test.cpp: 0.06 white, 0.45 coloured).
StateSpace tuned_roll_loop() {
  const std::string dir = std::string(AEROTUNE_SOURCE_DIR);
  Architecture arch = build_architecture(testing::reference_spec());
  const std::string gains = dir + "/tests/fixtures/tune/r50.gains.yaml";
  apply_gains(load_gains_file(gains), gains, arch);
  return arch.closed_loop(0, {"roll.cmd"}, {"phi"});
}

testing::Scenario tuned_scenario() {
  return {"R-50 tuned roll loop", tuned_roll_loop(), 300, 101, 0.5, 0.1};
}

TEST(FsfEstimate, WhiteNoiseR50TunedRollLoop) {
  testing::check_coverage(tuned_scenario(), 0.01, 0, 0, 0.06);
}
TEST(FsfEstimate, ColouredNoiseR50TunedRollLoop) {
  testing::check_coverage(tuned_scenario(), 0, 0.02, 0.9, 0.45);
}

TEST(FsfEstimate, WhiteNoiseR50SpecRollLoop) {
  testing::check_coverage(spec_scenario(), 0.01, 0, 0, 0.03);
}
TEST(FsfEstimate, ColouredNoiseR50SpecRollLoop) {
  testing::check_coverage(spec_scenario(), 0, 0.02, 0.9, 0.2);
}

}  // namespace
}  // namespace aerotune
