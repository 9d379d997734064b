// The quadrotor example as its README section runs it: tuned, a 30 deg
// roll step flown on the continuous model stays inside the actuator range
// (the actuator_use goal's 80 %), so the saturation never engages and the
// integrators never wind up; the overshoot goal holds in flight too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/run_cli.hpp"

namespace aerotune {
namespace {

using testing::run_cli;

const char* kSpec = "examples/quadrotor-attitude/quadrotor-attitude-spec.yaml";

TEST(QuadrotorExample, TunedThirtyDegreeStepStaysInsideTheActuatorRange) {
  const std::string gains = testing::temp_path(".gains.yaml");
  const testing::CliResult tuned = run_cli({"tune", kSpec, "-o", gains, "--quiet"});
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err << tuned.out;
  const std::string csv = testing::temp_path(".csv");
  const testing::CliResult r = run_cli({"simulate", kSpec, "--gains", gains, "--manoeuvre", "step",
                                        "--axis", "roll", "--amplitude-deg", "30", "-o", csv, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["time_saturated_s"].get<double>(), 0.0);
  EXPECT_LT(j["peak_actuator"].get<double>(), 0.8 + 1e-3);  // the actuator_use goal's bound
  EXPECT_LE(j["overshoot_pct"].get<double>(), 10.0);
  // 0.26 s tuned; a design that saturates (tuned without actuator_use) takes 0.74 s.
  EXPECT_LT(j["t90_s"].get<double>(), 0.3);
  // The roll integrator's state (actuator units) stays well inside the range.
  std::istringstream in(testing::read_text_file(csv));
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string h; std::getline(hs, h, ',');) names.push_back(h);
  const auto column = std::find(names.begin(), names.end(), "roll.rate.xI") - names.begin();
  ASSERT_LT(column, static_cast<long>(names.size())) << header;
  double peak = 0.0;
  int rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string cell;
    for (long c = 0; c <= column; ++c) std::getline(ls, cell, ',');
    peak = std::max(peak, std::abs(std::stod(cell)));
    ++rows;
  }
  EXPECT_GT(rows, 100);
  EXPECT_LT(peak, 0.1);  // 0.038 tuned; 0.43 when the step saturates and the integrator winds up
  std::remove(gains.c_str());
  std::remove(csv.c_str());
}

}  // namespace
}  // namespace aerotune
