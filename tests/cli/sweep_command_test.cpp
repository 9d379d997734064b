// aerotune sweep, run as a user would, on the roll loop whose actuator limit
// is known in closed form (tests/fixtures/sweep/roll-only.yaml): the JSON
// contract, the step CSV, the final gains passing analyze, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli/run_cli.hpp"

namespace aerotune::testing {
namespace {

const std::string kSpec = "tests/fixtures/sweep/roll-only.yaml";

bool exists(const std::string& path) { return std::ifstream(path).good(); }

TEST(SweepCommand, JsonCsvAndGainsThatPassAnalyze) {
  const std::string csv = temp_path(".csv"), gains = temp_path(".gains.yaml");
  const CliResult r = run_cli({"sweep", kSpec, "--axis", "roll", "--step-hz", "0.2",
                               "--tolerance-hz", "0.02", "-o", csv, "--gains-out", gains, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["axes"].size(), 1u);
  const auto& roll = j["axes"][0];
  for (const char* key : {"axis", "wn_hz", "stopped_by", "t90_s", "t90_reference_s", "peak_actuator"}) {
    EXPECT_TRUE(roll.contains(key)) << key;
  }
  // The filter's own t90 at the highest good wn: a critically damped
  // second order reaches 90 % at 3.8897 / wn.
  EXPECT_NEAR(roll["t90_reference_s"].get<double>(),
              3.8897 / (2.0 * M_PI * roll["wn_hz"].get<double>()), 0.006);
  EXPECT_TRUE(j["steps"][0].contains("second_phase"));
  EXPECT_EQ(roll["axis"], "roll");
  EXPECT_EQ(roll["stopped_by"], "actuator");
  // A wn / (2 e) = 1 for A = 30 deg: 1.652 Hz, a little less with feedback.
  const double limit_hz = 2.0 * std::exp(1.0) / (30.0 * M_PI / 180.0) / (2.0 * M_PI);
  EXPECT_LE(roll["wn_hz"].get<double>(), limit_hz * 1.005);
  EXPECT_GE(roll["wn_hz"].get<double>(), limit_hz * 0.95);
  EXPECT_GE(j["steps"].size(), 5u);
  EXPECT_TRUE(j["feasible"].get<bool>());

  const auto lines = lines_of(read_text_file(csv));
  ASSERT_EQ(lines.size(), j["steps"].size() + 1);
  EXPECT_EQ(lines[0].rfind("axis,phase,wn_hz,t90_ref_s,t90_s_nominal,soft,hard,feasible,", 0), 0u)
      << lines[0];

  const CliResult a = run_cli({"analyze", kSpec, "--gains", gains, "--json"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto ja = nlohmann::json::parse(a.out);
  EXPECT_TRUE(ja["feasible"].get<bool>());
  EXPECT_EQ(ja["parameters"]["roll.wn"].get<double>(), roll["wn_hz"].get<double>());
  std::remove(csv.c_str());
  std::remove(gains.c_str());
}

TEST(SweepCommand, BadInputIsExitTwoAndWritesNothing) {
  const std::string csv = temp_path(".csv"), gains = temp_path(".gains.yaml");
  CliResult r = run_cli({"sweep", kSpec, "--axis", "rol", "-o", csv, "--gains-out", gains});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("did you mean 'roll'"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(csv));
  EXPECT_FALSE(exists(gains));
  r = run_cli({"sweep", kSpec, "--step-hz", "0", "-o", csv});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("step_hz"), std::string::npos) << r.err;
  r = run_cli({"sweep", kSpec, "--gains-out", "/nonexistent-dir/g.yaml"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent-dir"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(csv));
}

}  // namespace
}  // namespace aerotune::testing
