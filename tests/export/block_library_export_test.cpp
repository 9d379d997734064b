// The exported C of every block of the library (the PID's two-degree-of-
// freedom and filtered forms, lead-lag, low-pass, the centre-width-depth
// notch, tunable_tf, tunable_ss and matrix_gain) compiled as strict C99 and
// run against the engine's DiscreteController on a closed-loop manoeuvre
// with a two-input plant: every actuator command, signal and the final
// state agree to 1e-12.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/blocks/plant.hpp"
#include "aerotune/export/c_export.hpp"
#include "aerotune/lti/analysis.hpp"
#include "export/export_test_helpers.hpp"
#include "support/diagram_builders.hpp"

namespace aerotune {
namespace {

constexpr double kTs = 0.004;

BlockInstance instance(const std::string& type, const std::string& name,
                       std::vector<std::string> ins, std::vector<std::string> outs,
                       std::vector<BlockOption> options = {},
                       std::vector<std::pair<std::string, double>> values = {},
                       std::vector<double> signs = {}) {
  std::vector<ParameterOverride> params;
  for (const auto& [n, v] : values) {
    ParameterOverride o;  // tunable as the type's default
    o.name = n;
    o.value = v;
    params.push_back(o);
  }
  return testing::block_instance(type, name, std::move(ins), std::move(outs), std::move(params),
                                 std::move(signs), kTs, std::move(options));
}

// Two damped rate integrators with cross-coupling: angles p1, p2 and rates v1, v2.
StateSpace two_axis_plant() {
  Eigen::MatrixXd a(4, 4), b(4, 2);
  a << 0, 1, 0, 0,  //
      0, -5, 0, 0.5,  //
      0, 0, 0, 1,  //
      0, 0.3, 0, -4;
  b << 0, 0, 20, 2, 0, 0, 1, 15;
  return StateSpace(a, b, Eigen::MatrixXd::Identity(4, 4), Eigen::MatrixXd::Zero(4, 2), 0.0,
                    {{"p1", ""}, {"v1", ""}, {"p2", ""}, {"v2", ""}}, {{"u1", ""}, {"u2", ""}},
                    {{"p1", ""}, {"v1", ""}, {"p2", ""}, {"v2", ""}});
}

Architecture library_architecture() {
  Diagram d;
  d.sample_time = kTs;
  d.inputs = {"r1", "r2"};
  d.plant_inputs = {"u1", "u2"};
  d.plant_outputs = {"p1", "v1", "p2", "v2"};
  d.analysis_points = {"u1", "u2"};
  auto& b = d.blocks;
  // Axis 1: angle P feeding a two-dof rate PID on a filtered rate, derivative
  // on the measurement, then a notch.
  b.push_back(instance("sum", "e1", {"r1", "p1"}, {"e1"}, {}, {}, {1.0, -1.0}));
  b.push_back(instance("gain", "angle1", {"e1"}, {"rate_ref1"}, {}, {{"k", 4.0}}));
  b.push_back(instance("low_pass", "gyro1", {"v1"}, {"v1f"}, {}, {{"fc", 60.0}, {"zeta", 0.6}}));
  b.push_back(instance("pid", "rate1", {"rate_ref1", "v1f", "ex1"}, {"u1c"},
                       {{"form", "two_dof", ""}, {"derivative_filter", "Tf", ""},
                        {"derivative_on", "measurement", ""}, {"integrator", "backward_euler", ""}},
                       {{"kP", 0.08}, {"kI", 0.3}, {"kD", 0.002}, {"Tf", 0.01}, {"b", 0.9}}));
  b.push_back(instance("notch", "notch1", {"u1c"}, {"u1n"}, {{"form", "centre_width_depth", ""}},
                       {{"fc", 40.0}, {"width", 15.0}, {"depth", -15.0}}));
  // Axis 2: lead-lag and a tunable transfer function on the angle error, an
  // errors-form PID with an N filter and Tustin.
  b.push_back(instance("sum", "e2", {"r2", "p2"}, {"e2"}, {}, {}, {1.0, -1.0}));
  b.push_back(instance("lead_lag", "lead2", {"e2"}, {"l2"}, {}, {{"k", 1.0}, {"fz", 2.0}, {"fp", 8.0}}));
  b.push_back(instance("tunable_tf", "tf2", {"l2"}, {"t2"}, {{"numerator", "1", ""}},
                       {{"den1", -1.2}, {"den2", 0.36}, {"num0", 0.1}, {"num1", 0.06}}));
  b.push_back(instance("gain", "neg_v2", {"v2"}, {"er2"}, {}, {{"k", -1.0}}));
  b.push_back(instance("pid", "rate2", {"t2", "er2", "ex2"}, {"u2c"},
                       {{"derivative_filter", "N", ""}, {"integrator", "tustin", ""},
                        {"derivative", "tustin", ""}},
                       {{"kP", 0.4}, {"kI", 0.2}, {"kD", 0.05}, {"N", 80.0}}));
  // Cross-feed: a tunable state-space on both angles through a matrix gain.
  b.push_back(instance("tunable_ss", "cross", {"p1", "p2"}, {"m1", "m2"},
                       {{"order", "2", ""}, {"inputs", "2", ""}, {"outputs", "2", ""}},
                       {{"A1_2", 0.1}, {"C1_1", 0.02}, {"C2_2", -0.03}, {"D1_2", 0.01}}));
  b.push_back(instance("matrix_gain", "mix", {"m1", "m2"}, {"c1", "c2"},
                       {{"outputs", "2", ""}, {"inputs", "2", ""}},
                       {{"K1_1", 0.5}, {"K1_2", 0.1}, {"K2_1", -0.2}, {"K2_2", 0.4}}));
  b.push_back(instance("sum", "sum1", {"u1n", "c1"}, {"u1s"}, {}, {}, {1.0, 1.0}));
  b.push_back(instance("sum", "sum2", {"u2c", "c2"}, {"u2s"}, {}, {}, {1.0, 1.0}));
  b.push_back(instance("saturation", "sat1", {"u1s"}, {"u1", "ex1"}, {}, {{"lower", -0.6}, {"upper", 0.6}}));
  b.push_back(instance("saturation", "sat2", {"u2s"}, {"u2", "ex2"}, {}, {{"lower", -0.5}, {"upper", 0.5}}));
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(std::make_unique<PlantBlock>("plant", kTs, two_axis_plant()));
  return Architecture(std::move(d), std::move(plants), {"two-axis"});
}

TEST(BlockLibraryExport, EveryNewBlockRunsInC99AsInTheEngineTo1e12) {
  const Architecture arch = library_architecture();
  // The manoeuvre is meaningful only on a stable loop.
  const StateSpace cl = arch.closed_loop(0, {"r1", "r2"}, {"p1", "p2"});
  ASSERT_LT(cl.a().eigenvalues().cwiseAbs().maxCoeff(), 1.0);

  const int steps = 1500;  // 6 s at 250 Hz
  Eigen::MatrixXd commands = Eigen::MatrixXd::Zero(steps, 2);
  for (int k = 0; k < steps; ++k) {
    const double t = k * kTs;
    commands(k, 0) = t >= 0.1 ? (t < 3.0 ? 3.0 : -1.0) : 0.0;  // saturates u1 at the steps
    commands(k, 1) = 1.5 * std::sin(2.0 * t) + (t >= 4.0 ? 3.0 : 0.0);
  }
  const testing::Recording rec = testing::record_manoeuvre(arch, commands, 700);
  const int num_states = static_cast<int>(rec.final_state.size());

  testing::TempDir dir;
  CExportOptions options;
  options.prefix = "lib";
  options.header_file = "lib_gains.h";
  ExportProvenance provenance;
  provenance.exported_utc = "2026-01-01T00:00:00Z";
  provenance.spec_path = "block-library";
  const CExport out = export_c(arch, provenance, options);
  testing::write_text(dir.file(options.header_file), out.gains_header);
  testing::write_text(dir.file(out.controller_header_file), out.controller_header);
  testing::write_text(dir.file(out.controller_source_file), out.controller_source);
  testing::write_text(dir.file("input.txt"), testing::driver_input(rec, arch.num_signals(), num_states));
  const std::string driver = std::string(AEROTUNE_SOURCE_DIR) + "/tests/export/controller_driver.c";
  const std::string cc = "gcc -std=c99 -pedantic -Wall -Wextra -Werror -Wshadow -Wconversion "
                         "-Wdouble-promotion -O2 -I" + dir.path();
  const std::string script =
      cc + " -c " + dir.file(out.controller_source_file) + " -o " + dir.file("c.o") + " && " + cc +
      " -DCONTROLLER_HEADER='\"lib_controller.h\"' -DUPPER_PREFIX=LIB -c " + driver + " -o " +
      dir.file("d.o") + " && gcc " + dir.file("c.o") + " " + dir.file("d.o") + " -o " +
      dir.file("run") + " > " + dir.file("cc.log") + " 2>&1";
  ASSERT_EQ(testing::run_shell(script), 0) << testing::read_text(dir.file("cc.log"));
  ASSERT_EQ(testing::run_shell(dir.file("run") + " " + dir.file("input.txt") + " " + dir.file("out.txt")), 0);
  const testing::DriverOutput got = testing::parse_driver_output(
      testing::read_text(dir.file("out.txt")), steps, rec.actuators.cols(), arch.num_signals(), num_states);

  // Both saturations engage, so the anti-windup paths run.
  EXPECT_EQ(rec.actuators.col(0).cwiseAbs().maxCoeff(), 0.6);
  EXPECT_EQ(rec.actuators.col(1).cwiseAbs().maxCoeff(), 0.5);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < steps; ++k) {
    for (Eigen::Index j = 0; j < rec.signals.cols(); ++j) {
      const double scale = std::max(1.0, rec.signals.col(j).cwiseAbs().maxCoeff());
      worst = std::max(worst, std::abs(got.signals(k, j) - rec.signals(k, j)) / scale);
    }
    for (Eigen::Index j = 0; j < rec.actuators.cols(); ++j) {
      worst = std::max(worst, std::abs(got.actuators(k, j) - rec.actuators(k, j)));
    }
  }
  EXPECT_LE(worst, 1e-12);
  const double x_scale = std::max(1.0, rec.final_state.cwiseAbs().maxCoeff());
  EXPECT_LE((got.final_state - rec.final_state).cwiseAbs().maxCoeff() / x_scale, 1e-12);
  std::printf("block library: largest C - engine difference %.3g\n", worst);
}

}  // namespace
}  // namespace aerotune
