// aerotune montecarlo, run as a user would on the uncertain climb spec
// (tests/fixtures/uncertainty): the report, the CSV of every sample, the
// same numbers on any thread count, no progress bar off a terminal, and
// bad input exit 2.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/run_cli.hpp"

namespace aerotune {
namespace {

using testing::CliResult;
using testing::lines_of;
using testing::read_text_file;
using testing::run_cli;
using testing::temp_path;

const std::string kSpec = "tests/fixtures/uncertainty/uncertain-climb-spec.yaml";

// A design of the spec (tuned on the nominal model), written once.
std::string gains_file() {
  static const std::string path = [] {
    const std::string p = temp_path(".gains.yaml");
    const CliResult r = run_cli({"tune", kSpec, "-o", p, "--starts", "1"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return p;
  }();
  return path;
}

TEST(MonteCarloCommand, JsonReportAndCsvOfEverySample) {
  const std::string csv = temp_path(".csv");
  const CliResult r = run_cli({"montecarlo", kSpec, "--gains", gains_file(), "--samples", "50",
                               "--seed", "4", "-o", csv, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "") << "no progress bar off a terminal";
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["samples"], 50);
  EXPECT_EQ(j["seed"], 4);
  EXPECT_EQ(j["parameters"], nlohmann::json::array({"pole", "gain"}));
  ASSERT_EQ(j["goals"].size(), 5u);  // four goals and the implicit stability goal
  for (const auto& g : j["goals"]) {
    EXPECT_EQ(g["applied"], 50);
    EXPECT_DOUBLE_EQ(g["share_met"].get<double>(), g["met"].get<double>() / 50.0);
    EXPECT_LE(g["values"]["p50"].get<double>(), g["values"]["max"].get<double>());
  }
  ASSERT_EQ(j["margins"].size(), 1u);
  EXPECT_EQ(j["margins"][0]["point"], "dcol");
  EXPECT_EQ(j["steps"][0]["axis"], "heave");
  const auto& worst = j["worst_sample"];
  EXPECT_GE(worst["parameters"]["pole"].get<double>(), 1.0);
  EXPECT_LE(worst["parameters"]["gain"].get<double>(), 4.0);

  const auto rows = lines_of(read_text_file(csv));
  ASSERT_EQ(rows.size(), 51u);
  EXPECT_EQ(rows[0],
            "sample,model,pole,gain,stable,margins,sensitivity,ff-authority,tracking,stability,"
            "dcol.disk_margin,dcol.gm_db,dcol.pm_deg,heave.t90_s,heave.overshoot_pct,"
            "heave.peak_actuator");
  EXPECT_EQ(rows[1].rfind("1,nominal,", 0), 0u) << rows[1];
  // The worst sample's row holds the reported parameters and hard value.
  const std::string row = rows[worst["sample"].get<int>()];
  EXPECT_NE(row.find(fmt::format("{}", worst["parameters"]["pole"].get<double>())), std::string::npos)
      << row;
  std::remove(csv.c_str());
}

TEST(MonteCarloCommand, SameNumbersOnAnyThreadCount) {
  const std::string a = temp_path(".csv"), b = temp_path(".csv");
  ASSERT_EQ(run_cli({"montecarlo", kSpec, "--gains", gains_file(), "--samples", "30", "--threads",
                     "1", "-o", a})
                .exit_code,
            0);
  ASSERT_EQ(run_cli({"montecarlo", kSpec, "--gains", gains_file(), "--samples", "30", "--threads",
                     "3", "-o", b})
                .exit_code,
            0);
  EXPECT_EQ(read_text_file(a), read_text_file(b));
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(MonteCarloCommand, TextReport) {
  const CliResult r = run_cli({"montecarlo", kSpec, "--gains", gains_file(), "--samples", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("Monte Carlo: 20 samples of nominal (pole, gain), seed 1", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("unstable samples: 0 of 20"), std::string::npos);
  EXPECT_NE(r.out.find("disk alpha"), std::string::npos);
  EXPECT_NE(r.out.find("Worst sample: "), std::string::npos);
}

TEST(MonteCarloCommand, BadInputIsExitTwo) {
  const CliResult none = run_cli({"montecarlo", "tests/fixtures/tune/heave-only.yaml", "--gains",
                                  gains_file(), "--samples", "5"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("no model of the spec has uncertain parameters"), std::string::npos)
      << none.err;
  const CliResult zero = run_cli({"montecarlo", kSpec, "--gains", gains_file(), "--samples", "0"});
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_NE(zero.err.find("samples = 0 violates samples >= 1"), std::string::npos) << zero.err;
  const std::string csv = "/nonexistent-dir/mc.csv";
  const CliResult dir = run_cli({"montecarlo", kSpec, "--gains", gains_file(), "--samples", "5", "-o", csv});
  EXPECT_EQ(dir.exit_code, 2) << dir.err;
}

}  // namespace
}  // namespace aerotune
