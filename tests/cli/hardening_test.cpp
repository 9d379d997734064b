// Bad input gets a located error and loses nothing; a bad design is
// analysed, not rejected. Each case a user or a fuzzer found.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/run_cli.hpp"

namespace aerotune {
namespace {

using Json = nlohmann::json;
using testing::lines_of;
using testing::run_cli;
using testing::temp_path;
using testing::write_temp_file;
namespace fs = std::filesystem;

const char* kSpec = "specs/r50-inner-loop.yaml";
const char* kGains = "tests/fixtures/tune/r50.gains.yaml";

std::string slurp(const std::string& path) { return testing::read_text_file(path); }

// The reference gains file with one line replaced.
std::string gains_with(const std::string& from, const std::string& to) {
  std::string text = slurp(std::string(AEROTUNE_SOURCE_DIR) + "/" + kGains);
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  return write_temp_file(text, ".gains.yaml");
}

// A copy of the reference spec in specs/ (its model paths resolve), edited.
std::string spec_with(const std::string& from, const std::string& to) {
  std::string text = slurp(std::string(AEROTUNE_SOURCE_DIR) + "/" + kSpec);
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const std::string path =
      std::string(AEROTUNE_SOURCE_DIR) + "/specs/.hardening-" + std::to_string(::getpid()) + "-" +
      std::to_string(std::hash<std::string>{}(from + to) % 100000) + ".yaml";
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// --- Bad designs are analysed, not rejected --------------------------------

// A wrong actuator sign: positive feedback on roll. Poles, stability and the
// unstable axes are reported; margins and the diverging steps are null with
// a note; exit 0.
TEST(Hardening, AnalyzeOfAnUnstableLoopReportsItAndExitsZero) {
  const std::string gains = gains_with("  roll.sign.k: 1\n", "  roll.sign.k: -1\n");
  const auto r = run_cli({"analyze", kSpec, "--gains", gains, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  ASSERT_EQ(j["models"].size(), 3u);
  for (const auto& m : j["models"]) {
    EXPECT_FALSE(m["stable"].get<bool>()) << m["name"];
    EXPECT_GT(m["spectral_radius"].get<double>(), 1.0);
    EXPECT_FALSE(m["poles_z"].empty());
    const auto axes = m["unstable_axes"].get<std::vector<std::string>>();
    EXPECT_NE(std::find(axes.begin(), axes.end(), "roll"), axes.end()) << m["name"];
  }
  for (const auto& l : j["loops"]) {
    EXPECT_TRUE(l["disk_margin"].is_null());
    EXPECT_TRUE(l["gain_margin_up_db"].is_null());
    ASSERT_EQ(l["notes"].size(), 1u);
    EXPECT_NE(l["notes"][0].get<std::string>().find("is unstable"), std::string::npos);
  }
  bool roll_diverges = false;
  for (const auto& s : j["steps"]) {
    if (s["axis"] == "roll") {
      roll_diverges = true;
      EXPECT_TRUE(s["t90_s"].is_null());
      EXPECT_NE(s["notes"][0].get<std::string>().find("diverges"), std::string::npos);
    }
  }
  EXPECT_TRUE(roll_diverges);
  // The goals are still evaluated: the stability goal fails, nothing throws.
  bool stability_fails = false;
  for (const auto& g : j["goals"]) {
    if (g["kind"] == "stability") stability_fails = stability_fails || !g["met"].get<bool>();
  }
  EXPECT_TRUE(stability_fails);

  const auto text = run_cli({"analyze", kSpec, "--gains", gains});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("(unstable: no margins)"), std::string::npos);
  EXPECT_NE(text.out.find("(diverges)"), std::string::npos);
  EXPECT_NE(text.out.find("\nNotes\n"), std::string::npos);
  std::remove(gains.c_str());
}

// An infinite margin's crossover frequency is no number: the text table
// prints '-', never 'nan' (JSON has null).
TEST(Hardening, AnalyzeTextPrintsNoNan) {
  const auto r = run_cli({"analyze", kSpec, "--gains", kGains});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("-inf"), std::string::npos);  // dped's gain margin down
}

TEST(Hardening, SimulateOfADivergingLoopReportsTheDivergence) {
  const std::string gains = gains_with("  roll.sign.k: 1\n", "  roll.sign.k: -1\n");
  const std::string csv = temp_path(".csv");
  const auto r = run_cli({"simulate", kSpec, "--gains", gains, "--axis", "roll", "--amplitude-deg",
                          "10", "--duration", "20", "-o", csv, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_TRUE(j["diverged"].get<bool>());
  EXPECT_GT(j["diverged_at_s"].get<double>(), 0.0);
  EXPECT_LT(j["diverged_at_s"].get<double>(), 20.0);
  bool noted = false;
  for (const auto& n : j["notes"]) noted = noted || n.get<std::string>().find("diverges") != std::string::npos;
  EXPECT_TRUE(noted) << r.out;
  EXPECT_TRUE(fs::exists(csv));  // the record up to the divergence
  std::remove(csv.c_str());
  std::remove(gains.c_str());
}

// --- Bad input found by fuzzing ---------------------------------------------

TEST(Hardening, InvalidUtf8InAModelFileIsALocatedInputError) {
  std::string text = slurp(std::string(AEROTUNE_SOURCE_DIR) + "/models/r50-hover.yaml");
  const auto at = text.find("vehicle:");
  ASSERT_NE(at, std::string::npos);
  const auto end = text.find('\n', at);
  text.replace(at, end - at, "vehicle: \"R-50 \xff\xfe\"");
  const std::string path = write_temp_file(text, ".yaml");
  const auto r = run_cli({"model", "info", path, "--json"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(path + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not valid UTF-8"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  std::remove(path.c_str());
}

// The reference model with one entry of A replaced: row `row`, first column.
std::string model_with_a_entry(int row, const std::string& value, const std::string& tag) {
  std::string text = slurp(std::string(AEROTUNE_SOURCE_DIR) + "/models/r50-hover.yaml");
  std::size_t bracket = text.find('[', text.find("A:"));
  for (int r = 0; r < row; ++r) bracket = text.find('[', bracket + 1);
  // The row's first entry, a number or a parameter's name (the model is
  // parametric): a number in its place either way.
  const auto first = text.find_first_not_of(' ', bracket + 1);
  const auto last = text.find_first_of(",]", first);
  text.replace(first, last - first, value);
  const std::string model = std::string(AEROTUNE_SOURCE_DIR) + "/models/.hardening-" + tag + "-" +
                            std::to_string(::getpid()) + ".yaml";
  std::ofstream(model, std::ios::binary) << text;
  return model;
}

// A(1,0) = 1.8e19 1/s: the discrete model's rounding error alone (eps |A|
// Ts) is beyond its entries; A(0,0) = 1e6 1/s: the pole grows by e^10000
// over one sample. Both are the model file's error, not an analysis.
TEST(Hardening, AModelTheSampleRateCannotRepresentIsALocatedInputError) {
  const struct {
    int row;
    const char* value;
    const char* expected;
  } cases[] = {{1, "1.8e19", ": model 'nominal': A[1][0] = 1.8e+19 1/s is beyond"},
               {0, "1e6", ": model 'nominal' has a pole with Re s = 1e+06 1/s"}};
  for (const auto& c : cases) {
    const std::string model = model_with_a_entry(c.row, c.value, std::to_string(c.row));
    const std::string spec =
        spec_with("../models/r50-hover.yaml", "../models/" + fs::path(model).filename().string());
    const std::string gains = temp_path(".gains.yaml");
    for (const auto& r : {run_cli({"analyze", spec}), run_cli({"tune", spec, "-o", gains})}) {
      EXPECT_EQ(r.exit_code, 2) << r.err;
      EXPECT_NE(r.err.find(fs::path(model).filename().string() + c.expected), std::string::npos)
          << r.err;
    }
    EXPECT_FALSE(fs::exists(gains));
    std::remove(model.c_str());
    std::remove(spec.c_str());
  }
}

TEST(Hardening, FsfWithASampleBeyondAnyMeasurementIsALocatedInputError) {
  std::string csv = "t,u,y\n";
  for (int k = 0; k < 2000; ++k) {
    csv += std::to_string(0.01 * k) + "," + ((k / 50) % 2 ? "0.3" : "-0.3") + "," +
           (k == 700 ? std::string("1e308") : std::to_string(0.1 * ((k / 50) % 2))) + "\n";
  }
  const std::string path = write_temp_file(csv, ".csv");
  const auto r = run_cli({"fsf", path, "--dt", "0.01", "--settling-s", "5"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(path + ":702: column 'y'"), std::string::npos) << r.err;
  std::remove(path.c_str());
}

TEST(Hardening, DidYouMeanForCaseKindAndTemplateTypos) {
  {
    const std::string spec = spec_with("kind: sensitivity", "kind: SENSITIVITY");
    const auto r = run_cli({"analyze", spec});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("(did you mean 'sensitivity'?)"), std::string::npos) << r.err;
    std::remove(spec.c_str());
  }
  {
    const std::string spec = spec_with("  - kind: gain ", "  - knd: gain ");
    const auto r = run_cli({"analyze", spec});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("unknown key 'knd' (did you mean 'kind'?)"), std::string::npos) << r.err;
    std::remove(spec.c_str());
  }
  {
    const std::string spec = spec_with("  template: cascaded", "  templat: cascaded");
    const auto r = run_cli({"analyze", spec});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("unknown key 'templat' (did you mean 'template'?)"), std::string::npos)
        << r.err;
    std::remove(spec.c_str());
  }
}

// --- Files and outputs -------------------------------------------------------

TEST(Hardening, ADeviceIsWrittenThroughAndALinkIsKept) {
  if (::geteuid() != 0) GTEST_SKIP() << "replacing /dev/full needs root, as the report says";
  const auto full = run_cli({"spec", "expand", kSpec, "-o", "/dev/full"});
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/full was replaced";
  EXPECT_EQ(full.exit_code, 1) << full.err;
  EXPECT_NE(full.err.find("No space left on device"), std::string::npos) << full.err;
}

TEST(Hardening, ASymbolicLinkIsKeptAndItsTargetReplaced) {
  const std::string target = temp_path(".json");
  const std::string link = temp_path(".link.json");
  std::ofstream(target) << "old";
  ASSERT_EQ(::symlink(target.c_str(), link.c_str()), 0);
  const auto r = run_cli({"spec", "expand", kSpec, "-o", link});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_NE(slurp(target).find("architecture:"), std::string::npos);
  std::remove(link.c_str());
  std::remove(target.c_str());
}

TEST(Hardening, AFullStandardOutputIsAnError) {
  const std::string err = temp_path(".err");
  const std::string command = "cd " + testing::shell_quote(AEROTUNE_SOURCE_DIR) + " && " +
                              testing::shell_quote(AEROTUNE_EXE) +
                              " model info models/r50-hover.yaml >/dev/full 2>" +
                              testing::shell_quote(err);
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(slurp(err).find("cannot write to standard output"), std::string::npos) << slurp(err);
  std::remove(err.c_str());
}

TEST(Hardening, InputsThatAreNotRegularFilesAreRefused) {
  const auto zero = run_cli({"analyze", "/dev/zero"});
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_NE(zero.err.find("/dev/zero: cannot read the spec file: it is not a regular file"),
            std::string::npos)
      << zero.err;
  const std::string fifo = temp_path(".fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto pipe = run_cli({"model", "info", fifo});
  EXPECT_EQ(pipe.exit_code, 2);
  EXPECT_NE(pipe.err.find("not a regular file"), std::string::npos) << pipe.err;
  std::remove(fifo.c_str());
  // Over the size cap (a sparse file: nothing is written to disk).
  const std::string big = temp_path(".yaml");
  {
    std::ofstream f(big);
  }
  ASSERT_EQ(::truncate(big.c_str(), std::int64_t{300} << 20), 0);
  const auto huge = run_cli({"model", "info", big});
  EXPECT_EQ(huge.exit_code, 2);
  EXPECT_NE(huge.err.find("input files over 256 MiB are refused"), std::string::npos) << huge.err;
  std::remove(big.c_str());
  // A missing file says why.
  const auto missing = run_cli({"analyze", "specs/no-such-spec.yaml"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("cannot read the spec file: No such file or directory"),
            std::string::npos)
      << missing.err;
}

TEST(Hardening, AMisspeltCommandFilterAxisIsAnError) {
  const std::string gains = gains_with("  roll: {wn_hz", "  rol: {wn_hz");
  const auto r = run_cli({"analyze", kSpec, "--gains", gains});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(gains + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no axis 'rol' (did you mean 'roll'?)"), std::string::npos) << r.err;
  std::remove(gains.c_str());
}

TEST(Hardening, ATaggedStringIsAStringLikeAQuotedOne) {
  for (const char* value : {"\"1.3\"", "!!str 1.3"}) {
    const std::string spec = spec_with("      wn_hz: 1.3\n      zeta: 1\n      notch: {wz: 11.880",
                                       std::string("      wn_hz: ") + value +
                                           "\n      zeta: 1\n      notch: {wz: 11.880");
    const auto r = run_cli({"analyze", spec});
    EXPECT_EQ(r.exit_code, 2) << value;
    EXPECT_NE(r.err.find("expected a finite number, got the string \"1.3\""), std::string::npos)
        << value << ": " << r.err;
    std::remove(spec.c_str());
  }
}

TEST(Hardening, AMissingOutputDirectoryIsReportedBeforeTheWork) {
  const auto r = run_cli({"analyze", kSpec, "-o", "/nonexistent-dir/report.txt"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("directory /nonexistent-dir does not exist"), std::string::npos) << r.err;
}

TEST(Hardening, TuneJsonWritesTheGainsFileOnlyWithTheReport) {
  // An output file in a directory that exists, a spec that fails to load:
  // nothing is written.
  const std::string out = temp_path(".gains.yaml");
  const std::string spec = spec_with("name: r50-inner-loop", "name: \"r50 \xc3\x28\"");
  const auto r = run_cli({"tune", spec, "--starts", "1", "--json", "-o", out});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not valid UTF-8"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  std::remove(spec.c_str());
}

}  // namespace
}  // namespace aerotune
