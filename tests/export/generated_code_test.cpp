// The exported C must be the engine's controller: generated for the
// reference architecture, compiled as strict C99 and as C++, run on the
// inputs of a closed-loop manoeuvre recorded from DiscreteController, every
// actuator command compared. The C is compiled once per test binary run.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "aerotune/export/c_export.hpp"
#include "aerotune/lti/analysis.hpp"
#include "export/export_test_helpers.hpp"

namespace aerotune {
namespace {

using testing::TempDir;

const char* const kCFlags = "gcc -std=c99 -pedantic -Wall -Wextra -Werror";
const char* const kCxxFlags = "g++ -Wall -Wextra -Werror";
// Stricter still for the generated controller itself: no implicit double
// arithmetic in float builds, no narrowing, full prototypes.
const char* const kControllerExtra = "-Wshadow -Wconversion -Wdouble-promotion -Wcast-qual";
const char* const kControllerCExtra = "-Wstrict-prototypes -Wmissing-prototypes";

struct Variant {
  Variant(std::string n, std::string p, bool single, bool cxx_ctrl, bool cxx_drv)
      : name(std::move(n)), prefix(std::move(p)), float_precision(single), cxx_controller(cxx_ctrl),
        cxx_driver(cxx_drv) {}
  std::string name;     // "c99-double"
  std::string prefix;   // export prefix
  bool float_precision;
  bool cxx_controller;  // controller compiled as C++ (else C99)
  bool cxx_driver;      // driver compiled as C++ (else C99)
  int compile_status = -1;
  std::string log;      // compiler output
  std::string binary;
};

class GeneratedCode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    arch_ = std::make_unique<Architecture>(testing::tuned_reference_architecture());
    recording_ = std::make_unique<testing::Recording>(testing::record_manoeuvre(
        *arch_, testing::manoeuvre_commands(*arch_, kSteps), kResetAt));
    num_states_ = static_cast<int>(recording_->final_state.size());
    testing::write_text(dir_->file("input.txt"),
                            testing::driver_input(*recording_, arch_->num_signals(), num_states_));
    testing::Recording few = *recording_;  // a few steps, for the slow valgrind runs
    few.commands.conservativeResize(3, Eigen::NoChange);
    few.measurements.conservativeResize(3, Eigen::NoChange);
    few.reset_at = 1;
    testing::write_text(dir_->file("input-short.txt"),
                            testing::driver_input(few, arch_->num_signals(), num_states_));

    // Two exports: double under the default prefix, float under another.
    for (const bool single : {false, true}) {
      CExportOptions options;
      options.prefix = single ? "r50f" : "aerotune";
      options.precision = single ? CPrecision::kFloat : CPrecision::kDouble;
      options.header_file = options.prefix + "_gains.h";
      ExportProvenance provenance;
      provenance.exported_utc = "2026-01-01T00:00:00Z";
      provenance.spec_path = "specs/r50-inner-loop.yaml";
      const CExport out = export_c(*arch_, provenance, options);
      const std::string sub = dir_->file(options.prefix);
      std::filesystem::create_directories(sub);
      testing::write_text(sub + "/" + options.header_file, out.gains_header);
      testing::write_text(sub + "/" + out.controller_header_file, out.controller_header);
      testing::write_text(sub + "/" + out.controller_source_file, out.controller_source);
    }

    variants_ = {{"c99-double", "aerotune", false, false, false},
                 {"c99-float", "r50f", true, false, false},
                 {"cxx-double", "aerotune", false, true, true},
                 {"cxx-float", "r50f", true, true, true},
                 {"c-controller-cxx-caller", "aerotune", false, false, true}};
    // Compile every variant in parallel in one shell.
    std::string script;
    for (auto& v : variants_) script += compile_command(v) + " &\n";
    script += "wait\n";
    testing::run_shell(script);
    for (auto& v : variants_) {
      v.log = testing::read_text(dir_->file(v.name + ".log"));
      const std::string rc = testing::read_text(dir_->file(v.name + ".rc"));
      v.compile_status = rc.empty() ? -1 : std::stoi(rc);
    }
  }

  static void TearDownTestSuite() {
    variants_.clear();
    recording_.reset();
    arch_.reset();
    dir_.reset();
  }

  // Compiles controller and driver to objects (each with its own language
  // and flags) and links them; exit status to NAME.rc, output to NAME.log.
  static std::string compile_command(Variant& v) {
    const std::string sub = dir_->file(v.prefix);
    const std::string upper = v.prefix == "r50f" ? "R50F" : "AEROTUNE";
    const std::string src = std::string(AEROTUNE_SOURCE_DIR) + "/tests/export/controller_driver.c";
    v.binary = dir_->file(v.name);
    const std::string ctrl_cc = v.cxx_controller
                                    ? std::string(kCxxFlags) + " -x c++ " + kControllerExtra
                                    : std::string(kCFlags) + " " + kControllerExtra + " " + kControllerCExtra;
    const std::string drv_cc = v.cxx_driver ? std::string(kCxxFlags) + " -x c++" : std::string(kCFlags);
    const std::string linker = v.cxx_driver || v.cxx_controller ? "g++" : "gcc";
    const std::string log = dir_->file(v.name + ".log");
    return "( " + ctrl_cc + " -O2 -g -c -I" + sub + " " + sub + "/" + v.prefix + "_controller.c -o " +
           v.binary + "-ctrl.o && " + drv_cc + " -O2 -g -c -I" + sub + " -DCONTROLLER_HEADER='\"" +
           v.prefix + "_controller.h\"' -DUPPER_PREFIX=" + upper + " " + src + " -o " + v.binary +
           "-drv.o && " + linker + " " + v.binary + "-ctrl.o " + v.binary + "-drv.o -o " + v.binary +
           " ) >" + log + " 2>&1; echo $? >" + dir_->file(v.name + ".rc");
  }

  static const Variant& variant(const std::string& name) {
    for (const auto& v : variants_) {
      if (v.name == name) return v;
    }
    throw std::runtime_error("no variant " + name);
  }

  // Runs a compiled driver on the recorded inputs and parses its output.
  static testing::DriverOutput run(const Variant& v, const std::string& wrapper = "") {
    const std::string out = v.binary + ".out";
    const int rc = testing::run_shell(wrapper + " " + v.binary + " " + dir_->file("input.txt") +
                                          " " + out + " 2>" + out + ".err");
    if (rc != 0) {
      throw std::runtime_error(v.name + " exited " + std::to_string(rc) + ": " +
                               testing::read_text(out + ".err"));
    }
    return testing::parse_driver_output(testing::read_text(out), kSteps,
                                            recording_->actuators.cols(), arch_->num_signals(),
                                            num_states_);
  }

  // Largest |got - want| / max(|want|, floor) over a matrix; `floor` is the
  // scale below which a value counts as near zero (the actuator range for
  // actuator commands, a signal's own peak for signals).
  static double max_relative_error(const Eigen::MatrixXd& got, const Eigen::MatrixXd& want,
                                   const Eigen::VectorXd& floor, Eigen::Index* where_row,
                                   Eigen::Index* where_col) {
    double worst = 0.0;
    for (Eigen::Index j = 0; j < want.cols(); ++j) {
      for (Eigen::Index k = 0; k < want.rows(); ++k) {
        const double scale = std::max({std::abs(want(k, j)), floor(j), 1e-300});
        const double e = std::abs(got(k, j) - want(k, j)) / scale;
        if (!(e <= worst)) {  // NaN counts as worst
          worst = std::isnan(e) ? INFINITY : e;
          *where_row = k;
          *where_col = j;
        }
      }
    }
    return worst;
  }

  void expect_matches_engine(const std::string& name, double tolerance) {
    const Variant& v = variant(name);
    ASSERT_EQ(v.compile_status, 0) << v.name << " failed to compile:\n" << v.log;
    const testing::DriverOutput got = run(v);
    const testing::Recording& want = *recording_;
    Eigen::Index row = 0, col = 0;
    // Actuators: relative, near zero relative to the actuator range (1).
    const double act_error = max_relative_error(
        got.actuators, want.actuators, Eigen::VectorXd::Ones(want.actuators.cols()), &row, &col);
    EXPECT_LE(act_error, tolerance) << v.name << ": actuator " << arch_->diagram().plant_inputs[col]
                                    << " at step " << row << ": C " << got.actuators(row, col)
                                    << ", engine " << want.actuators(row, col);
    // Every signal (finds the block that diverges first), relative to its
    // peak or to 1 (the actuator range) if smaller: a signal that is the
    // difference of two O(1) values (a saturation excess) carries their
    // round-off.
    const Eigen::VectorXd peaks =
        want.signals.cwiseAbs().colwise().maxCoeff().transpose().cwiseMax(1.0);
    const double sig_error = max_relative_error(got.signals, want.signals, peaks, &row, &col);
    EXPECT_LE(sig_error, tolerance) << v.name << ": signal " << arch_->signal_name(static_cast<int>(col))
                                    << " at step " << row << ": C " << got.signals(row, col)
                                    << ", engine " << want.signals(row, col);
    const Eigen::MatrixXd got_x = got.final_state.transpose();
    const Eigen::MatrixXd want_x = want.final_state.transpose();
    const Eigen::VectorXd x_floor = Eigen::VectorXd::Constant(want_x.cols(), want_x.cwiseAbs().maxCoeff());
    EXPECT_LE(max_relative_error(got_x, want_x, x_floor, &row, &col), tolerance)
        << v.name << ": final state entry " << col;
    RecordProperty(name + "_max_actuator_error", fmt::format("{:.3g}", act_error));
    std::printf("%s: largest actuator error %.3g, signal error %.3g (relative)\n", name.c_str(),
                act_error, sig_error);
  }

  static constexpr int kSteps = 600;   // 6 s at 100 Hz
  static constexpr int kResetAt = 150;  // reset mid-run, mid-doublet
  static std::unique_ptr<TempDir> dir_;
  static std::unique_ptr<Architecture> arch_;
  static std::unique_ptr<testing::Recording> recording_;
  static int num_states_;
  static std::vector<Variant> variants_;
};

std::unique_ptr<TempDir> GeneratedCode::dir_;
std::unique_ptr<Architecture> GeneratedCode::arch_;
std::unique_ptr<testing::Recording> GeneratedCode::recording_;
int GeneratedCode::num_states_ = 0;
std::vector<Variant> GeneratedCode::variants_;

// The recorded manoeuvre is what the comparison needs: a stable loop, both
// actuators driven into their limits for a while (so the saturation and
// the back-calculation run), and the mid-run reset.
TEST_F(GeneratedCode, ManoeuvreSaturatesAndExercisesAntiWindup) {
  EXPECT_TRUE(is_stable(arch_->closed_loop(0, arch_->diagram().inputs, {"phi"})));
  const auto& r = *recording_;
  for (const char* actuator : {"dlat", "dcol"}) {
    const auto& pi = arch_->diagram().plant_inputs;
    const auto col = std::find(pi.begin(), pi.end(), actuator) - pi.begin();
    int saturated = 0;
    const double limit = actuator == std::string("dlat") ? 0.25 : 1.0;
    for (Eigen::Index k = 0; k < r.actuators.rows(); ++k) saturated += std::abs(r.actuators(k, col)) == limit;
    EXPECT_GE(saturated, 20) << actuator << " at its limit in too few samples: " << saturated;
    EXPECT_LT(saturated, r.actuators.rows() / 2) << actuator;
  }
  for (const char* aw : {"roll.aw", "heave.aw"}) {
    EXPECT_GT(r.signals.col(arch_->signal_index(aw)).cwiseAbs().maxCoeff(), 0.1) << aw;
  }
  // The reset zeroed the controller: the command filter restarts from rest.
  const int ref = arch_->signal_index("roll.ref");
  EXPECT_EQ(r.signals(kResetAt, ref), 0.0);
  EXPECT_GT(std::abs(r.signals(kResetAt - 1, ref)), 0.05);
}

TEST_F(GeneratedCode, CompilesAsStrictC99AndAsCxx) {
  for (const auto& v : variants_) {
    EXPECT_EQ(v.compile_status, 0) << v.name << ":\n" << v.log;
    EXPECT_EQ(v.log, "") << v.name << " printed diagnostics";
  }
}

TEST_F(GeneratedCode, DoubleC99MatchesEngineTo1e12) { expect_matches_engine("c99-double", 1e-12); }
TEST_F(GeneratedCode, DoubleCxxMatchesEngineTo1e12) { expect_matches_engine("cxx-double", 1e-12); }
TEST_F(GeneratedCode, CControllerLinksIntoCxxCaller) {
  expect_matches_engine("c-controller-cxx-caller", 1e-12);
}
TEST_F(GeneratedCode, FloatC99MatchesEngineTo1e5) { expect_matches_engine("c99-float", 1e-5); }
TEST_F(GeneratedCode, FloatCxxMatchesEngineTo1e5) { expect_matches_engine("cxx-float", 1e-5); }

// The float build really runs in float: it differs from the engine by more
// than double round-off (else the comparison above would not test float).
TEST_F(GeneratedCode, FloatBuildDiffersFromDoubleAtFloatRoundOff) {
  const Variant& v = variant("c99-float");
  ASSERT_EQ(v.compile_status, 0) << v.log;
  const testing::DriverOutput got = run(v);
  const double diff = (got.actuators - recording_->actuators).cwiseAbs().maxCoeff();
  EXPECT_GT(diff, 1e-9);
}

TEST_F(GeneratedCode, ValgrindFindsNoErrors) {
  if (!testing::have_program("valgrind")) GTEST_SKIP() << "valgrind is not installed";
  const Variant& v = variant("c99-double");
  ASSERT_EQ(v.compile_status, 0) << v.log;
  const std::string vg = "valgrind --error-exitcode=1 --leak-check=full -q --log-file=" +
                         dir_->file("valgrind.log");
  EXPECT_NO_THROW(run(v, vg)) << testing::read_text(dir_->file("valgrind.log"));
  EXPECT_EQ(testing::read_text(dir_->file("valgrind.log")), "");
}

// The valgrind check can fail: the same driver with the state left
// uninitialised (no init call) is reported.
TEST_F(GeneratedCode, ValgrindReportsAMissingInit) {
  if (!testing::have_program("valgrind")) GTEST_SKIP() << "valgrind is not installed";
  const std::string sub = dir_->file("aerotune");
  const std::string bin = dir_->file("skip-init");
  const std::string src = std::string(AEROTUNE_SOURCE_DIR) + "/tests/export/controller_driver.c";
  ASSERT_EQ(testing::run_shell("gcc -std=c99 -O0 -g -I" + sub +
                                   " -DSKIP_INIT -DCONTROLLER_HEADER='\"aerotune_controller.h\"'"
                                   " -DUPPER_PREFIX=AEROTUNE " + sub + "/aerotune_controller.c " +
                                   src + " -o " + bin + " 2>/dev/null"),
            0);
  const int rc = testing::run_shell("valgrind --error-exitcode=1 -q --log-file=/dev/null " + bin +
                                        " " + dir_->file("input-short.txt") + " " + bin + ".out");
  EXPECT_EQ(rc, 1);
}

}  // namespace
}  // namespace aerotune
