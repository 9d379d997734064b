// examples/r50-identification/run.sh as its README runs it: every step
// exits 0, the fitted model is a model file that model info reads, its
// rotor derivatives are near the truth, and the design tuned on the
// fitted model has, on the true model, the margins the fitted model
// predicts (within 1 dB and 5 deg), the roll, pitch and heave margins of
// the design tuned on the true model too.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/run_cli.hpp"

namespace aerotune::testing {
namespace {

TEST(R50IdentificationExample, RunsTheChainFromExcitationToADesignOnTheFittedModel) {
  const std::string out = temp_path("-ident");
  const std::string log = temp_path(".log");
  const std::string command = "cd " + shell_quote(AEROTUNE_SOURCE_DIR) + " && AEROTUNE=" + shell_quote(AEROTUNE_EXE) +
                              " OUT=" + shell_quote(out) + " examples/r50-identification/run.sh >" + shell_quote(log) +
                              " 2>&1";
  const int status = std::system(command.c_str());
  const std::string text = read_text_file(log);
  ASSERT_EQ(status, 0) << text;
  for (const char* step : {"== 1.", "== 2.", "== 3.", "== 4.", "== 5.", "== 6."}) {
    EXPECT_NE(text.find(step), std::string::npos) << step << "\n" << text;
  }
  EXPECT_NE(text.find("Final"), std::string::npos) << text;
  EXPECT_NE(text.find("Margins"), std::string::npos) << text;

  const CliResult info = run_cli({"model", "info", out + "/r50-fitted.yaml", "--json"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const nlohmann::json j = nlohmann::json::parse(info.out);
  ASSERT_TRUE(j["parametric"].get<bool>());
  // Lb, Ma, tau_f within 20 % of the published 166.1, 82.57, 0.04631.
  for (const auto& p : j["parameters"]) {
    const std::string name = p["name"].get<std::string>();
    const double v = p["value"].get<double>();
    const double published = name == "Lb" ? 166.1 : name == "Ma" ? 82.57 : name == "tau_f" ? 0.04631 : 0.0;
    if (published != 0.0) {
      EXPECT_NEAR(v, published, 0.2 * published) << name;
    }
  }

  const auto margins = [&](const std::string& spec, const std::string& gains) {
    const CliResult r = run_cli({"analyze", out + "/" + spec, "--gains", out + "/" + gains, "--json"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out)["loops"];
  };
  const nlohmann::json predicted = margins("spec-fitted.yaml", "fitted.gains.yaml");
  const nlohmann::json flown = margins("spec-true.yaml", "fitted.gains.yaml");
  const nlohmann::json designed = margins("spec-true.yaml", "true.gains.yaml");
  ASSERT_EQ(predicted.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string point = predicted[i]["point"].get<std::string>();
    const double gm = predicted[i]["gain_margin_db"].get<double>(), pm = predicted[i]["phase_margin_deg"].get<double>();
    EXPECT_NEAR(gm, flown[i]["gain_margin_db"].get<double>(), 1.0) << point;
    EXPECT_NEAR(pm, flown[i]["phase_margin_deg"].get<double>(), 5.0) << point;
    EXPECT_NEAR(pm, designed[i]["phase_margin_deg"].get<double>(), 5.0) << point;
    // The yaw loop's gain margin is at Nyquist, 26-34 dB: a shallow
    // minimum that the two designs place differently.
    if (point != "dped") {
      EXPECT_NEAR(gm, designed[i]["gain_margin_db"].get<double>(), 1.0) << point;
    }
  }
}

}  // namespace
}  // namespace aerotune::testing
