// The static-output-feedback H-infinity example from the command line: a
// Tustin plant (direct feedthrough u -> y, so u = K y is an algebraic loop)
// tuned to the continuous closed-form optimum K* = -1/r^2,
// ||T_wz||_inf = r/sqrt(1 + r^2) (r = 0.5, examples/.../plant.yaml), and its
// controller exported.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/run_cli.hpp"

namespace aerotune {
namespace {

using testing::run_cli;

const char* kSpec = "examples/hinf-static-output-feedback/spec.yaml";

TEST(HinfExample, TunesToTheClosedFormOptimumAndExports) {
  const double r = 0.5;
  const std::string gains = testing::temp_path(".gains.yaml");
  const testing::CliResult tuned = run_cli({"tune", kSpec, "-o", gains, "--json"});
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err << tuned.out;
  const auto j = nlohmann::json::parse(tuned.out);
  EXPECT_TRUE(j["feasible"].get<bool>());
  EXPECT_NEAR(j["soft"].get<double>(), r / std::sqrt(1.0 + r * r), 1e-9);
  EXPECT_NEAR(j["parameters"]["K.K1_1"].get<double>(), -1.0 / (r * r), 1e-4);
  // The closed-loop pole is Tustin's image of s = K* - 1 = -5.
  const double ts = 0.01, s = -1.0 - 1.0 / (r * r);
  EXPECT_NEAR(j["models"][0]["spectral_radius"].get<double>(),
              (1.0 + s * ts / 2.0) / (1.0 - s * ts / 2.0), 1e-6);

  const std::string header = testing::temp_path(".h");
  const testing::CliResult exported =
      run_cli({"export", gains, "--spec", kSpec, "--c-header", header});
  EXPECT_EQ(exported.exit_code, 0) << exported.err;
}

}  // namespace
}  // namespace aerotune
