// aerotune report, run as a user would: the page carries analyze's JSON
// exactly, is self-contained and small; bad input exits 2 at its file and
// line and writes nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/run_cli.hpp"

namespace aerotune::testing {
namespace {

const char* kSpec = "specs/r50-inner-loop.yaml";
const char* kGains = "tests/fixtures/tune/r50.gains.yaml";

// The JSON in the page's aerotune-data element.
nlohmann::ordered_json page_data(const std::string& html) {
  const std::string open = "id=\"aerotune-data\">";
  const auto at = html.find(open);
  const auto end = html.find("</script>", at);
  return nlohmann::ordered_json::parse(html.substr(at + open.size(), end - at - open.size()));
}

TEST(ReportCommand, PageCarriesAnalyzeJsonExactly) {
  const std::string out = temp_path(".html");
  const CliResult r = run_cli({"report", kSpec, "--gains", kGains, "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("soft 0.2739, hard 1 (feasible)"), std::string::npos) << r.out;
  const std::string html = read_text_file(out);
  EXPECT_LT(html.size(), 3000000u);
  const CliResult a = run_cli({"analyze", kSpec, "--gains", kGains, "--json"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto data = page_data(html);
  EXPECT_EQ(data["analysis"], nlohmann::ordered_json::parse(a.out));
  // The same text, to the last digit printed.
  EXPECT_EQ(data["analysis"].dump(2) + "\n", a.out);
  EXPECT_EQ(data["report"]["gains"]["file"], kGains);
  EXPECT_EQ(data["report"]["warnings"].size(), 0u);
  // --json prints the same data.
  const CliResult j = run_cli({"report", kSpec, "--gains", kGains, "-o", temp_path(".html"), "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(nlohmann::ordered_json::parse(j.out), data);
  // Deterministic: the same input gives the same bytes.
  const std::string again = temp_path(".html");
  ASSERT_EQ(run_cli({"report", kSpec, "--gains", kGains, "-o", again}).exit_code, 0);
  EXPECT_EQ(read_text_file(again), html);
}

TEST(ReportCommand, GainsTunedFromOtherSpecContentsAreFlagged) {
  std::string gains = read_text_file(std::string(AEROTUNE_SOURCE_DIR) + "/" + kGains);
  const auto at = gains.find("fnv1a64:");
  gains.replace(at, 24, "fnv1a64:0000000000000000");
  const std::string file = write_temp_file(gains, ".yaml");
  const CliResult r = run_cli({"report", kSpec, "--gains", file, "-o", temp_path(".html"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto data = nlohmann::ordered_json::parse(r.out);
  ASSERT_EQ(data["report"]["warnings"].size(), 1u);
  EXPECT_NE(data["report"]["warnings"][0].get<std::string>().find("fnv1a64:0000000000000000 recorded"),
            std::string::npos);
}

TEST(ReportCommand, GainsForAnotherSpecIsExitTwoAtItsLine) {
  // The reference gains with the roll axis named otherwise: another spec's file.
  std::string gains = read_text_file(std::string(AEROTUNE_SOURCE_DIR) + "/" + kGains);
  const auto first = gains.find("  roll.wn:");
  for (auto at = gains.find("  roll."); at != std::string::npos; at = gains.find("  roll.", at)) {
    gains.replace(at, 7, "  bank.");
  }
  const std::string file = write_temp_file(gains, ".yaml");
  int line = 1;
  for (std::size_t i = 0; i < first; ++i) line += gains[i] == '\n';
  const std::string out = temp_path(".html");
  const CliResult r = run_cli({"report", kSpec, "--gains", file, "-o", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(file + ":" + std::to_string(line) + ": parameters.bank.wn: the spec has no parameter 'bank.wn'"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(ReportCommand, MissingTunableParameterNamesTheParametersLine) {
  std::string gains = read_text_file(std::string(AEROTUNE_SOURCE_DIR) + "/" + kGains);
  const auto at = gains.find("  yaw.c:");
  gains.erase(at, gains.find('\n', at) - at + 1);
  // The map's line: where its first entry starts, after `parameters:` (io/yaml_node.hpp).
  const auto params = gains.find("\nparameters:");
  int line = 1;
  for (std::size_t i = 0; i <= params; ++i) line += gains[i] == '\n';
  line += 1;
  const std::string file = write_temp_file(gains, ".yaml");
  const CliResult r = run_cli({"report", kSpec, "--gains", file, "-o", temp_path(".html")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(file + ":" + std::to_string(line) + ": parameters: missing tunable parameter(s) yaw.c"),
            std::string::npos)
      << r.err;
}

TEST(ReportCommand, SweepWithAMissingColumnIsExitTwoAndWritesNothing) {
  const std::string csv = write_temp_file(
      "axis,phase,wn_hz,t90_ref_s,t90_s_nominal,t90_s_soft-rotor,t90_s_stiff-rotor,worst_goal,worst_value,ok,stopped_by\n"
      "roll,step,1.3,0.5,0.6,0.6,0.6,g,0.9,true,\n",
      ".csv");
  const std::string out = temp_path(".html");
  const CliResult r = run_cli({"report", kSpec, "--gains", kGains, "-o", out, "--sweep", csv});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(csv + ":1: header has no column 'peak_actuator'"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(ReportCommand, UnwritableOutputsAreExitTwoBeforeAnyWork) {
  // Checked before the analysis, and before looking for a browser.
  ::setenv("AEROTUNE_CHROMIUM", "/nonexistent/chromium", 1);
  const std::string out = temp_path(".html");
  const std::string missing = temp_path("-dir") + "/svg";
  CliResult r = run_cli({"report", kSpec, "--gains", kGains, "-o", out, "--svg-dir", missing});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(missing + ": cannot write the SVG figures' directory: directory"), std::string::npos) << r.err;
  const std::string file = write_temp_file("not a directory", ".txt");
  r = run_cli({"report", kSpec, "--gains", kGains, "-o", out, "--svg-dir", file});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--svg-dir " + file + ": not a directory"), std::string::npos) << r.err;
  ::unsetenv("AEROTUNE_CHROMIUM");
  r = run_cli({"report", kSpec, "--gains", kGains, "-o", temp_path("-none") + "/report.html"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cannot write the report: directory"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(ReportCommand, SvgDirWithoutABrowserIsExitOneAndWritesNothing) {
  const std::string out = temp_path(".html");
  const std::string dir = temp_path("-svg");
  ::setenv("AEROTUNE_CHROMIUM", "/nonexistent/chromium", 1);
  const CliResult r = run_cli({"report", kSpec, "--gains", kGains, "-o", out, "--svg-dir", dir});
  ::unsetenv("AEROTUNE_CHROMIUM");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--svg-dir: the figures are drawn as SVG by a headless Chromium, and there is none"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace aerotune::testing
