// aerotune tune, run as a user would, on a one-axis spec around a
// first-order plant (tests/fixtures/tune/heave-only.yaml) that tunes in a
// fraction of a second: the JSON contract, the gains file that `analyze`
// reproduces exactly, determinism across thread counts, and bad input.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "cli/run_cli.hpp"

namespace aerotune::testing {
namespace {

const std::string kSpec = "tests/fixtures/tune/heave-only.yaml";

bool exists(const std::string& path) { return std::ifstream(path).good(); }

// The `parameters:` section of a gains file (the provenance holds a time).
std::string parameters_of(const std::string& gains_text) {
  const auto pos = gains_text.find("\nparameters:");
  return pos == std::string::npos ? std::string() : gains_text.substr(pos);
}

TEST(TuneCommand, JsonReportsEveryGoalAndAnalyzeReproducesIt) {
  const std::string gains = temp_path(".gains.yaml");
  const CliResult r = run_cli({"tune", kSpec, "-o", gains, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"goals", "soft", "hard", "feasible", "time_s", "evaluations", "models",
                          "loops", "steps", "parameters"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["feasible"].get<bool>());
  EXPECT_LE(j["hard"].get<double>(), 1.0);
  EXPECT_GT(j["evaluations"].get<int>(), 2);
  EXPECT_GT(j["time_s"].get<double>(), 0.0);
  // 4 goals + the implicit stability goal, on 2 models each.
  ASSERT_EQ(j["goals"].size(), 10u);
  double soft = 0.0, hard = 0.0;
  for (const auto& g : j["goals"]) {
    for (const char* key : {"name", "kind", "model", "hard", "value"}) {
      EXPECT_TRUE(g.contains(key)) << key;
    }
    const double v = g["value"].get<double>();
    if (g["hard"].get<bool>()) {
      hard = std::max(hard, v);
      EXPECT_LE(v, 1.0) << g["name"] << " " << g["model"];
    } else {
      soft = std::max(soft, v);
    }
  }
  EXPECT_EQ(soft, j["soft"].get<double>());
  EXPECT_EQ(hard, j["hard"].get<double>());
  // The tracking gap improved on the start point's.
  const CliResult start = run_cli({"analyze", kSpec, "--json"});
  ASSERT_EQ(start.exit_code, 0) << start.err;
  EXPECT_LT(j["soft"].get<double>(), nlohmann::json::parse(start.out)["soft"].get<double>());

  // analyze of the written gains: the same goal values, bit for bit, and the
  // same margins.
  ASSERT_TRUE(exists(gains));
  const CliResult a = run_cli({"analyze", kSpec, "--gains", gains, "--json"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto ja = nlohmann::json::parse(a.out);
  ASSERT_EQ(ja["goals"].size(), j["goals"].size());
  for (std::size_t i = 0; i < j["goals"].size(); ++i) {
    EXPECT_EQ(ja["goals"][i]["name"], j["goals"][i]["name"]);
    EXPECT_EQ(ja["goals"][i]["value"].get<double>(), j["goals"][i]["value"].get<double>()) << i;
  }
  EXPECT_EQ(ja["loops"], j["loops"]);
  EXPECT_EQ(ja["parameters"], j["parameters"]);
  std::remove(gains.c_str());
}

TEST(TuneCommand, TextVerdictAndGoalTable) {
  const std::string gains = temp_path(".gains.yaml");
  const CliResult r = run_cli({"tune", kSpec, "-o", gains, "--starts", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0].rfind("Final: soft ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("(feasible)"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find(" evaluations, "), std::string::npos) << lines[0];
  EXPECT_NE(r.out.find("margins"), std::string::npos);
  EXPECT_NE(r.out.find("pass"), std::string::npos);
  EXPECT_EQ(r.out.find("FAIL"), std::string::npos);
  EXPECT_EQ(r.err.find("start 1 of"), std::string::npos) << "progress only on a terminal";
  const std::string text = read_text_file(gains);
  for (const char* key : {"spec_hash: \"fnv1a64:", "seed: 3", "feasible: true", "heave.kP:",
                          "heave: {wn_hz: 0.8"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
  std::remove(gains.c_str());
}

// A gain held by its bound is reported; the others are not at theirs.
TEST(TuneCommand, ReportsTheParametersThatEndAtABound) {
  std::string text = read_text_file(kSpec);
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
  };
  const std::string dir = std::string(AEROTUNE_SOURCE_DIR) + "/tests/fixtures/tune/";
  replace("file: first-order-climb.yaml", "file: " + dir + "first-order-climb.yaml");
  replace("file: first-order-climb-slow.yaml", "file: " + dir + "first-order-climb-slow.yaml");
  // The tracking goal wants more proportional gain than this.
  replace("kP: {start: 0.2, lower: 0, upper: 10}", "kP: {start: 0.2, lower: 0, upper: 0.25}");
  const std::string spec = write_temp_file(text, ".yaml");
  const std::string gains = temp_path(".gains.yaml");
  const CliResult r = run_cli({"tune", spec, "-o", gains, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("active_bounds"));
  bool kp_listed = false;
  for (const auto& b : j["active_bounds"]) {
    const double value = b["value"].get<double>(), bound = b["bound"].get<double>();
    EXPECT_LE(std::abs(value - bound), 1e-5) << b;
    if (b["parameter"] == "heave.kP") {
      kp_listed = true;
      EXPECT_EQ(b["side"], "upper");
      EXPECT_EQ(bound, 0.25);
    }
  }
  EXPECT_TRUE(kp_listed) << j["active_bounds"];
  const CliResult t = run_cli({"tune", spec, "-o", gains});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("Tuned parameters at a bound"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("heave.kP"), std::string::npos);
  // The unconstrained tune (kP in [0, 10]) takes more proportional gain than
  // the 0.25 that held it above. Its own active bounds are exactly the
  // tuned gains whose values sit at a bound of the spec (y within the
  // tolerance, 1e-6 of the range): the report and the parameters agree.
  const CliResult free = run_cli({"tune", kSpec, "-o", gains, "--json"});
  ASSERT_EQ(free.exit_code, 0) << free.err;
  // Parsed into a variable: a range-for over a member of a temporary would
  // read the document after it is destroyed.
  const auto free_json = nlohmann::json::parse(free.out);
  EXPECT_GT(free_json["parameters"]["heave.kP"].get<double>(), 0.25 + 1e-3);
  const std::map<std::string, std::pair<double, double>> spec_bounds = {
      {"heave.kP", {0, 10}}, {"heave.kI", {0, 10}}, {"heave.a", {-0.99, 0.99}},
      {"heave.b", {-0.99, 0.99}}, {"heave.c", {-10, 10}}};
  std::set<std::string> at_bound, listed;
  for (const auto& [name, range] : spec_bounds) {
    const double v = free_json["parameters"][name].get<double>();
    const double tolerance = 1e-6 * (range.second - range.first);
    if (std::abs(v - range.first) <= tolerance || std::abs(v - range.second) <= tolerance) at_bound.insert(name);
  }
  for (const auto& b : free_json["active_bounds"]) listed.insert(b["parameter"].get<std::string>());
  EXPECT_EQ(listed, at_bound) << free_json["active_bounds"];
  std::remove(spec.c_str());
  std::remove(gains.c_str());
}

// uncertainty: worst-case: rounds reported, the model set in the gains file.
TEST(TuneCommand, WorstCaseRoundsAndTheModelSetInTheGainsFile) {
  const std::string dir = std::string(AEROTUNE_SOURCE_DIR) + "/tests/fixtures/uncertainty/";
  std::string text = read_text_file(dir + "uncertain-climb-spec.yaml");
  const std::string from = "file: uncertain-climb.yaml}";
  text.replace(text.find(from), from.size(),
               "file: " + dir + "uncertain-climb.yaml, uncertainty: worst-case}");
  const std::string spec = write_temp_file(text, ".yaml");
  const std::string gains = temp_path(".gains.yaml");
  const CliResult r = run_cli({"tune", spec, "-o", gains, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("worst_case"));
  const auto& w = j["worst_case"];
  EXPECT_EQ(w["converged"], true);
  ASSERT_GE(w["rounds"].size(), 2u);
  EXPECT_EQ(w["rounds"][0]["models"], 1);
  EXPECT_EQ(w["rounds"][0]["added"], true);
  EXPECT_GT(w["rounds"][0]["worst"]["hard"].get<double>(), 1.0);
  EXPECT_TRUE(w["rounds"][0]["worst"]["parameters"].contains("pole"));
  EXPECT_EQ(w["rounds"].back()["added"], false);
  EXPECT_EQ(w["models_added"][0], "nominal-worst-1");
  // Every goal is reported on every model of the final set.
  EXPECT_EQ(j["goals"].size(), 5u * (w["models_added"].size() + 1));
  const std::string file = read_text_file(gains);
  EXPECT_NE(file.find("worst_case_models:\n  - {name: \"nominal-worst-1\", of: \"nominal\", values: {pole: "),
            std::string::npos)
      << file;
  EXPECT_NE(file.find("models: [\"nominal\", \"nominal-worst-1\""), std::string::npos) << file;
  // The file reads back: analyze evaluates the design on the set it was tuned
  // on, every goal on every model to the bit of tune's own report.
  const CliResult a = run_cli({"analyze", spec, "--gains", gains, "--json"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto ja = nlohmann::json::parse(a.out);
  ASSERT_EQ(ja["goals"].size(), j["goals"].size());
  for (std::size_t g = 0; g < j["goals"].size(); ++g) {
    EXPECT_EQ(ja["goals"][g]["model"], j["goals"][g]["model"]);
    EXPECT_EQ(ja["goals"][g]["value"], j["goals"][g]["value"]) << ja["goals"][g];
  }
  EXPECT_EQ(ja["soft"], j["soft"]);
  EXPECT_EQ(ja["hard"], j["hard"]);
  // A loop command flies the added model by name.
  const CliResult sim = run_cli({"simulate", spec, "--gains", gains, "--axis", "heave", "--model",
                                 "nominal-worst-1", "--amplitude", "1", "--json"});
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  // A record that does not fit the spec is bad input, with its line.
  const auto rewritten = [&](const std::string& from, const std::string& to) {
    std::string text = file;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return write_temp_file(text, ".gains.yaml");
  };
  const std::string wrong_of = rewritten("of: \"nominal\"", "of: \"nominl\"");
  const CliResult bad_of = run_cli({"analyze", spec, "--gains", wrong_of});
  EXPECT_EQ(bad_of.exit_code, 2);
  const std::size_t record = file.find("  - {name: \"nominal-worst-1\"");
  const long record_line = 1 + std::count(file.begin(), file.begin() + static_cast<long>(record), '\n');
  EXPECT_NE(bad_of.err.find(fmt::format("{}:{}: worst_case_models[0].of", wrong_of, record_line)),
            std::string::npos)
      << bad_of.err;
  EXPECT_NE(bad_of.err.find("did you mean 'nominal'"), std::string::npos) << bad_of.err;
  const std::string wrong_name = rewritten("values: {pole: ", "values: {pol: ");
  const CliResult bad_name = run_cli({"analyze", spec, "--gains", wrong_name});
  EXPECT_EQ(bad_name.exit_code, 2);
  EXPECT_NE(bad_name.err.find("values.pol: model 'nominal' has no uncertain parameter 'pol' (did you mean 'pole'?)"),
            std::string::npos)
      << bad_name.err;
  std::remove(wrong_of.c_str());
  std::remove(wrong_name.c_str());
  const CliResult t = run_cli({"tune", spec, "-o", gains});
  EXPECT_NE(t.out.find("Worst-case search ("), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("round 1: tuned on 1 model"), std::string::npos) << t.out;
  std::remove(spec.c_str());
  std::remove(gains.c_str());
}

TEST(TuneCommand, SameSeedSameGainsOnAnyThreadCount) {
  const std::string g1 = temp_path(".gains.yaml"), g2 = temp_path(".gains.yaml");
  const CliResult r1 = run_cli({"tune", kSpec, "-o", g1, "--starts", "3", "--seed", "11",
                                "--threads", "1", "--quiet"});
  const CliResult r2 = run_cli({"tune", kSpec, "-o", g2, "--starts", "3", "--seed", "11",
                                "--threads", "3", "--quiet"});
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const std::string p1 = parameters_of(read_text_file(g1));
  EXPECT_FALSE(p1.empty());
  EXPECT_EQ(p1, parameters_of(read_text_file(g2)));
  std::remove(g1.c_str());
  std::remove(g2.c_str());
}

TEST(TuneCommand, UnreachableHardGoalIsExitOneAndNamesIt) {
  // |S| <= -3 dB at every frequency: impossible (the loop gain falls off
  // towards Nyquist, where |S| -> 1).
  std::string spec = read_text_file(std::string(AEROTUNE_SOURCE_DIR) + "/" + kSpec);
  spec.replace(spec.find("peak_db: 5"), 10, "peak_db: -3");
  const std::string path = std::string(AEROTUNE_SOURCE_DIR) + "/tests/fixtures/tune/.impossible.yaml";
  std::ofstream(path) << spec;
  const std::string gains = temp_path(".gains.yaml");
  const CliResult r = run_cli({"tune", path, "-o", gains, "--starts", "1"});
  std::remove(path.c_str());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("hard goals not met"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("goal 'sensitivity'"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("(infeasible)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("FAIL"), std::string::npos) << r.out;
  // The closest design is still written, marked as such.
  EXPECT_NE(read_text_file(gains).find("feasible: false"), std::string::npos);
  std::remove(gains.c_str());
}

TEST(TuneCommand, BadInputIsExitTwoAndWritesNothing) {
  const std::string gains = temp_path(".gains.yaml");
  CliResult r = run_cli({"tune", kSpec, "-o", gains, "--backend", "ipot"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("did you mean 'ipopt'"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(gains));
  r = run_cli({"tune", kSpec, "-o", gains, "--starts", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("starts >= 1"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(gains));
  r = run_cli({"tune", "tests/fixtures/tune/no-such-spec.yaml", "-o", gains});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no-such-spec.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(gains));
  // An output directory that does not exist: refused before the tune runs.
  r = run_cli({"tune", kSpec, "-o", "/nonexistent-dir/g.yaml", "--starts", "1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent-dir/g.yaml"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace aerotune::testing
