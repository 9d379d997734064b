// aerotune analyze / spec expand, run as a user would.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli/run_cli.hpp"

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
