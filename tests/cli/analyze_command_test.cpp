// aerotune analyze / spec expand, run as a user would.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "aerotune/io/model_file.hpp"
#include "cli/run_cli.hpp"
#include "support/reference_problem.hpp"
#include "support/structural_modes.hpp"

namespace aerotune::testing {
namespace {

TEST(AnalyzeCommand, ReferenceSpecStartGainsStabiliseEveryModel) {
  const CliResult r = run_cli({"analyze", "specs/r50-inner-loop.yaml", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["spec"], "specs/r50-inner-loop.yaml");
  EXPECT_EQ(j["parameters"].size(), 23u + 4u * 2u /*cf*/ + 2u * 4u /*notch*/ + 4u /*kaw*/ + 4u * 2u /*sign gains*/ + 4u * 2u /*sat*/);
  ASSERT_EQ(j["models"].size(), 3u);
  for (const auto& m : j["models"]) {
    EXPECT_TRUE(m["stable"].get<bool>()) << m["name"];
    EXPECT_LT(m["spectral_radius"].get<double>(), 1.0);
  }
  // One entry per analysis point per model, with the contract's fields.
  ASSERT_EQ(j["loops"].size(), 12u);
  for (const auto& l : j["loops"]) {
    for (const char* key : {"point", "model", "gain_margin_db", "phase_margin_deg", "gm_crossover_hz",
                            "pm_crossover_hz", "disk_margin", "peak_sensitivity_db"}) {
      EXPECT_TRUE(l.contains(key)) << key;
    }
    // The disk margin is the size of the disk: |S - 1/2| <= 1/alpha.
    EXPECT_GT(l["disk_margin"].get<double>(), 0.0);
    // The guaranteed margins never exceed the classical ones.
    const double pm = l["phase_margin_deg"].get<double>();
    EXPECT_LE(l["disk_phase_margin_deg"].get<double>(), std::abs(pm) + 1e-9) << l["point"];
  }
  ASSERT_EQ(j["steps"].size(), 12u);
  for (const auto& s : j["steps"]) {
    EXPECT_TRUE(s["t90_s"].is_number()) << s["axis"];
    EXPECT_GT(s["peak_actuator"].get<double>(), 0.0);
  }
}

TEST(AnalyzeCommand, InfiniteMarginsAreNullWithANote) {
  const CliResult r = run_cli({"analyze", "specs/r50-inner-loop.yaml", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  int nulls = 0;
  for (const auto& l : j["loops"]) {
    if (l["gain_margin_down_db"].is_null()) {
      ++nulls;
      bool noted = false;
      for (const auto& n : l["notes"]) noted = noted || n.get<std::string>().find("gain_margin_down_db") == 0;
      EXPECT_TRUE(noted) << l.dump();
    }
  }
  EXPECT_GT(nulls, 0);  // yaw and heave tolerate any gain reduction
}

TEST(AnalyzeCommand, BadGainsFileIsExitTwo) {
  const std::string gains = write_temp_file("parameters:\n  roll.kPP: 1\n", ".yaml");
  const CliResult r = run_cli({"analyze", "specs/r50-inner-loop.yaml", "--gains", gains});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the spec has no parameter 'roll.kPP' (did you mean 'roll.kP'?)"), std::string::npos)
      << r.err;
}

// analyze of a spec around a 1200-state model: on a terminal (script(1)
// gives it one) a progress line after a second, erased at the end; in a
// pipe none. The report is the same either way.
TEST(AnalyzeCommand, ALongAnalysisShowsProgressOnATerminalOnly) {
  const std::string dir = testing::temp_path("-large");
  std::filesystem::create_directories(dir);
  const Model hover = load_model_file(testing::source_path("models/r50-hover.yaml"));
  const StateSpace sys = testing::with_structural_modes(hover.system, testing::structural_modes_for_states(1200));
  std::ofstream(dir + "/r50-1200.yaml") << testing::model_file_text(sys, "r50-1200", "a test");
  std::ofstream(dir + "/spec.yaml") << testing::spec_text_around(
      testing::read_text_file(testing::source_path("specs/r50-inner-loop.yaml")), "r50-1200", "r50-1200.yaml");
  const auto piped = run_cli({"analyze", dir + "/spec.yaml", "--json"});
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.err, "");
  const auto j = nlohmann::json::parse(piped.out);
  ASSERT_EQ(j["models"].size(), 1u);
  EXPECT_EQ(j["models"][0]["poles_z"].size(), 1200u + 20u) << "plant and controller states";
  const std::string transcript = dir + "/typescript";
  const std::string command = testing::shell_quote(AEROTUNE_EXE) + " analyze " +
                              testing::shell_quote(dir + "/spec.yaml") + " --json > " +
                              testing::shell_quote(dir + "/out.json");
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(std::system(("script -qec " + testing::shell_quote(command) + " " +
                         testing::shell_quote(transcript) + " > /dev/null 2>&1").c_str()),
            0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string shown = testing::read_text_file(transcript);
  if (seconds > 1.5) {  // a machine fast enough to finish within the second shows nothing
    EXPECT_NE(shown.find("\r  analyze: "), std::string::npos) << shown;
    EXPECT_NE(shown.find("\r\33[K"), std::string::npos) << shown;  // erased
  }
  EXPECT_EQ(nlohmann::json::parse(testing::read_text_file(dir + "/out.json")), j);
  std::filesystem::remove_all(dir);
}

TEST(SpecCommand, ExpandPrintsEveryBlock) {
  const CliResult r = run_cli({"spec", "expand", "specs/r50-inner-loop.yaml"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"name: roll.pid", "type: notch", "name: heave.pi", "inputs: [+roll.ref, -phi]",
                        "kP: {value: 0.3, tunable: true, lower: 0, upper: 10}", "aw: roll.aw"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  }
}

}  // namespace
}  // namespace aerotune::testing
