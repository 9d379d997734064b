// Manoeuvre sequences against hand-computed samples.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "aerotune/core/error.hpp"
#include "aerotune/sim/manoeuvre.hpp"

namespace aerotune {
namespace {

Diagram two_axes(double ts) {
  Diagram d;
  d.sample_time = ts;
  d.inputs = {"roll.cmd", "pitch.cmd"};
  AxisSpec roll, pitch;
  roll.name = "roll";
  roll.command = "roll.cmd";
  pitch.name = "pitch";
  pitch.command = "pitch.cmd";
  d.axes = {roll, pitch};
  return d;
}

void expect_column(const Eigen::MatrixXd& u, int col, const std::vector<double>& want) {
  ASSERT_EQ(u.rows(), static_cast<Eigen::Index>(want.size()));
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_EQ(u(k, col), want[k]) << "sample " << k;
  EXPECT_EQ(u.col(1 - col).cwiseAbs().maxCoeff(), 0.0);  // the other axis stays at zero
}

TEST(Manoeuvre, StepSwitchesAtItsStartSample) {
  Manoeuvre m;
  m.amplitude = 0.5;
  m.start = 0.3;  // 3 * 0.1 in floating point is 0.30000000000000004: still on the edge
  expect_column(manoeuvre_inputs(two_axes(0.1), "pitch", m, 6), 1, {0, 0, 0, 0.5, 0.5, 0.5});
}

TEST(Manoeuvre, DoubletIsPlusThenMinusForOnePulseEach) {
  Manoeuvre m;
  m.kind = ManoeuvreKind::kDoublet;
  m.amplitude = 2.0;
  m.start = 1.0;
  m.pulse_width = 1.0;
  expect_column(manoeuvre_inputs(two_axes(0.5), "roll", m, 8), 0, {0, 0, 2, 2, -2, -2, 0, 0});
}

TEST(Manoeuvre, ThreeTwoOneOne) {
  Manoeuvre m;
  m.kind = ManoeuvreKind::k3211;
  m.amplitude = 1.0;
  m.start = 0.0;
  m.pulse_width = 0.5;
  expect_column(manoeuvre_inputs(two_axes(0.5), "roll", m, 9), 0, {1, 1, 1, -1, -1, 1, -1, 0, 0});
}

TEST(Manoeuvre, TableIsLinearlyInterpolatedAndHeldAtTheEnds) {
  Manoeuvre m;
  m.kind = ManoeuvreKind::kTable;
  m.table = {{0.5, 0.0}, {1.5, 2.0}, {2.5, 2.0}, {3.0, -1.0}};
  const Eigen::MatrixXd u = manoeuvre_inputs(two_axes(0.25), "roll", m, 14);
  const std::vector<double> want = {0,   0,   0,   0.5, 1.0, 1.5,  2.0,
                                    2.0, 2.0, 2.0, 2.0, 0.5, -1.0, -1.0};
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(u(k, 0), want[k], 1e-15) << k;
}

TEST(Manoeuvre, UnknownAxisSuggestsTheNearest) {
  Manoeuvre m;
  try {
    manoeuvre_inputs(two_axes(0.1), "rol", m, 3);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'roll'"), std::string::npos) << e.what();
  }
  m.pulse_width = 0.0;
  m.kind = ManoeuvreKind::kDoublet;
  EXPECT_THROW(manoeuvre_inputs(two_axes(0.1), "roll", m, 3), InputError);
}

}  // namespace
}  // namespace aerotune
