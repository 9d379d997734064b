// aerotune relay / fsf, run as a user would: on a model file and on a loop of
// the reference spec (--spec/--gains/--axis), with bad input.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "cli/run_cli.hpp"
#include "ident/test_systems.hpp"

namespace aerotune::testing {
namespace {

const std::string kSpec = "specs/r50-inner-loop.yaml";  // run_cli runs in the source dir
const std::string kSpecPath = std::string(AEROTUNE_SOURCE_DIR) + "/" + kSpec;

// A numeric CSV: the header's names and the rows.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  Eigen::VectorXd column(std::size_t c) const {
    Eigen::VectorXd v(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t k = 0; k < rows.size(); ++k) v(static_cast<Eigen::Index>(k)) = rows[k].at(c);
    return v;
  }
};

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  for (const char ch : line) {
    if (ch == ',') {
      out.push_back(field);
      field.clear();
    } else {
      field += ch;
    }
  }
  out.push_back(field);
  return out;
}

Csv read_csv(const std::string& path) {
  Csv csv;
  const std::vector<std::string> lines = lines_of(read_text_file(path));
  if (lines.empty()) return csv;
  csv.header = split_commas(lines[0]);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<double> row;
    for (const std::string& f : split_commas(lines[i])) row.push_back(std::stod(f));
    csv.rows.push_back(row);
  }
  return csv;
}

bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

// Independent simulation of a discrete SISO channel from rest.
Eigen::VectorXd simulate(const StateSpace& sys, const Eigen::VectorXd& u) {
  return simulate_siso(sys, u);
}

// Roll gains for the tests: the start values move the roll loop too slowly
// for a 20 s record (a 0.06 1/s mode, 95 % overshoot). kP 6, kI 10, kD 0.8
// settle the roll step in 2.3 s with 9 % overshoot and GM 14 dB / PM 66 deg
// at dlat on the nominal model (`aerotune analyze`); every other parameter
// keeps its start value.
const std::map<std::string, double> kRollGains = {
    {"roll.kP", 6.0}, {"roll.kI", 10.0}, {"roll.kD", 0.8}};

// The spec's architecture at its start values with `overrides` applied.
Architecture architecture(const std::map<std::string, double>& overrides) {
  Architecture arch = build_architecture(load_tuning_spec(kSpecPath));
  for (const auto& [name, value] : overrides) arch.set_parameter(arch.parameter_index(name), value);
  return arch;
}

// A gains file made by the library from those values.
std::string gains_file(const std::map<std::string, double>& overrides) {
  return write_temp_file(format_gains_file(gains_from_architecture(architecture(overrides))),
                         ".yaml");
}

// A loop of the spec (command -> controlled, every loop closed) with those
// gains, built here from the library, not through the command.
StateSpace spec_loop(const std::map<std::string, double>& overrides, int model,
                     const std::string& command, const std::string& controlled) {
  return architecture(overrides).closed_loop(model, {command}, {controlled});
}
StateSpace roll_loop(const std::map<std::string, double>& overrides) {
  return spec_loop(overrides, 0, "roll.cmd", "phi");  // model 0: nominal
}

// Three discrete first-order lags in a chain, gain 2, pole a = exp(-dt / 0.2 s)
// each: a low-pass loop, where the describing function is accurate.
constexpr double kLagA = 0.951229424500714;  // exp(-0.01 / 0.2)
std::string lag_model_yaml() {
  const double b = 1.0 - kLagA;
  return fmt::format(
      "format: aerotune-model/1\nname: lag3\nsample_time: 0.01\nstates: [x1, x2, x3]\n"
      "inputs: [r]\noutputs: [y]\n"
      "A:\n  - [{a}, 0, 0]\n  - [{b}, {a}, 0]\n  - [0, {b}, {a}]\n"
      "B:\n  - [{kb}]\n  - [0]\n  - [0]\nC:\n  - [0, 0, 1]\n",
      fmt::arg("a", kLagA), fmt::arg("b", b), fmt::arg("kb", 2.0 * b));
}

StateSpace lag_model() {
  const double b = 1.0 - kLagA;
  Eigen::MatrixXd a(3, 3), bm(3, 1), c(1, 3), d(1, 1);
  a << kLagA, 0, 0, b, kLagA, 0, 0, b, kLagA;
  bm << 2.0 * b, 0, 0;
  c << 0, 0, 1;
  d << 0;
  return StateSpace(a, bm, c, d, 0.01);
}

// The record's shape: header t,u,y, `rows` rows at t = k dt, u = +-d.
void expect_relay_record(const Csv& csv, int rows, double d) {
  ASSERT_EQ(csv.header, (std::vector<std::string>{"t", "u", "y"}));
  ASSERT_EQ(csv.rows.size(), static_cast<std::size_t>(rows));
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    ASSERT_EQ(csv.rows[k].size(), 3u) << "row " << k;
    EXPECT_NEAR(csv.rows[k][0], 0.01 * static_cast<double>(k), 1e-12) << "row " << k;
    EXPECT_EQ(std::abs(csv.rows[k][1]), d) << "row " << k;
  }
}

// Observed oscillation against the describing-function prediction, segment
// by segment, within relative tolerances.
void expect_prediction(const nlohmann::json& report, std::size_t segments, double freq_tol,
                       double amp_tol) {
  ASSERT_EQ(report["segments"].size(), segments) << report.dump(2);
  for (const auto& s : report["segments"]) {
    ASSERT_TRUE(s["observed"].is_object()) << s.dump();
    ASSERT_TRUE(s["predicted"].is_object()) << s.dump();
    const double w = s["observed"]["frequency_rad_s"], wp = s["predicted"]["frequency_rad_s"];
    const double a = s["observed"]["amplitude"], ap = s["predicted"]["amplitude"];
    const std::string figures = fmt::format(
        "{} {}-{} s: observed {:.4f} rad/s amplitude {:.4f}; predicted {:.4f} rad/s "
        "amplitude {:.4f}",
        s["path"].get<std::string>(), s["start_s"].get<double>(), s["end_s"].get<double>(), w, a,
        wp, ap);
    EXPECT_NEAR(w / wp, 1.0, freq_tol) << figures;
    EXPECT_NEAR(a / ap, 1.0, amp_tol) << figures;
    std::printf("%s\n", figures.c_str());
  }
}

TEST(IdentCommand, RelayOnAModelFile) {
  const std::string model = write_temp_file(lag_model_yaml(), ".yaml");
  const std::string out = temp_path(".csv");
  const CliResult r = run_cli({"relay", model, "--d", "0.5", "--eps", "0.05", "--duration", "20",
                               "--schedule", "relay:10,integrator:10", "-o", out, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv csv = read_csv(out);
  expect_relay_record(csv, 2000, 0.5);
  // y is the model driven by the recorded u (an independent simulation).
  const Eigen::VectorXd y = simulate(lag_model(), csv.column(1));
  EXPECT_LT((csv.column(2) - y).cwiseAbs().maxCoeff(), 1e-12);
  // On a low-pass loop the first-harmonic approximation is good: 3 % in
  // frequency (the period is measured in whole samples), 8 % in amplitude.
  const auto report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["model"], "lag3");
  expect_prediction(report, 2, 0.03, 0.08);
}

TEST(IdentCommand, RelayOnTheReferenceSpecLoop) {
  const std::string gains = gains_file(kRollGains);
  const std::string out = temp_path(".csv");
  const CliResult r =
      run_cli({"relay", kSpec, "--gains", gains, "--axis", "roll", "--d", "0.3", "--eps", "0.1",
               "--duration", "20", "--schedule", "relay:10,integrator:10", "-o", out, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("start values"), std::string::npos) << r.err;
  const Csv csv = read_csv(out);
  expect_relay_record(csv, 2000, 0.3);
  // The command drove roll.cmd of the tuned architecture and measured phi.
  const Eigen::VectorXd y = simulate(roll_loop(kRollGains), csv.column(1));
  EXPECT_LT((csv.column(2) - y).cwiseAbs().maxCoeff(), 1e-12);
  const auto report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["spec"], kSpec);
  EXPECT_EQ(report["model"], "nominal");
  EXPECT_EQ(report["axis"], "roll");
  EXPECT_EQ(report["input"], "roll.cmd");
  EXPECT_EQ(report["output"], "phi");
  // The closed loop passes the relay's 3rd harmonic (3 w = 27 rad/s) far
  // more than a low-pass lag, so the prediction is looser: observed 8.98 vs
  // 9.42 rad/s and 4.77 vs 5.06 rad/s (-5 %, -6 %), amplitudes +14 %, +18 %.
  expect_prediction(report, 2, 0.08, 0.25);
}

TEST(IdentCommand, RelayWithoutGainsUsesTheStartValuesAndSaysSo) {
  const std::string out_default = temp_path(".csv"), out_file = temp_path(".csv");
  const CliResult a = run_cli({"relay", kSpec, "--axis", "pitch", "--model", "stiff-rotor",
                               "--duration", "3", "-o", out_default});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.err.find("no --gains given: using the spec's start values"), std::string::npos)
      << a.err;
  const CliResult b = run_cli({"relay", kSpec, "--gains", gains_file({}), "--axis", "pitch",
                               "--model", "stiff-rotor", "--duration", "3", "-o", out_file});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const std::string text = read_text_file(out_default);
  EXPECT_EQ(text, read_text_file(out_file));
  EXPECT_EQ(lines_of(text).size(), 301u);
  // --axis and --model chose pitch.cmd -> theta on stiff-rotor (model 2).
  const Csv csv = read_csv(out_file);
  const Eigen::VectorXd y = simulate(spec_loop({}, 2, "pitch.cmd", "theta"), csv.column(1));
  EXPECT_LT((csv.column(2) - y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((csv.column(2) - simulate(spec_loop({}, 0, "pitch.cmd", "theta"), csv.column(1)))
                .cwiseAbs()
                .maxCoeff(),
            1e-6);  // and the model matters
}

TEST(IdentCommand, RelayBadSpecNamesAreExitTwoAndWriteNothing) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--axis", "rol"}, "--axis 'rol': the spec has no such axis (did you mean 'roll'?)"},
      {{}, "--axis is required with a tuning spec (axes: roll, pitch, yaw, heave)"},
      {{"--axis", "roll", "--model", "nomnal"},
       "--model 'nomnal': the spec has no such model (did you mean 'nominal'?)"},
      {{"--axis", "roll", "--output", "p"}, "--input/--output name model channels"},
      {{"--axis", "roll", "--disturbance-input", "dlatt"},
       "--disturbance-input dlatt: architecture: no signal named 'dlatt' (did you mean 'dlat'?)"},
      {{"--axis", "roll", "--gains", "no-such-gains.yaml"}, "no-such-gains.yaml"},
      {{"--axis", "roll", "--dt", "0.02"},
       "--dt 0.02: the loop of specs/r50-inner-loop.yaml runs at the controller's sample time"},
  };
  for (const Case& c : cases) {
    const std::string out = temp_path(".csv");
    std::vector<std::string> args = {"relay", kSpec, "--duration", "1", "-o", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << c.message << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(file_exists(out)) << c.message;
  }
}

TEST(IdentCommand, RelayDisturbanceAtAPlantInputOfTheSpecLoop) {
  // The disturbance enters at dlat: y then differs from the noise-free loop,
  // and with zero disturbance it equals it.
  const std::string gains = gains_file(kRollGains);
  const std::string with = temp_path(".csv"), without = temp_path(".csv");
  for (const auto& [path, std] : {std::pair{with, "0.05"}, std::pair{without, "0"}}) {
    const CliResult r =
        run_cli({"relay", kSpec, "--gains", gains, "--axis", "roll", "--duration", "5",
                 "--disturbance-input", "dlat", "--disturbance-std", std, "-o", path});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const Csv a = read_csv(with), b = read_csv(without);
  const Eigen::VectorXd y = simulate(roll_loop(kRollGains), b.column(1));
  EXPECT_LT((b.column(2) - y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((a.column(2) - simulate(roll_loop(kRollGains), a.column(1))).cwiseAbs().maxCoeff(),
            1e-4);
}

// fsf with the designed loop beside the estimate, on a lightly noisy relay
// record of the tuned roll loop (white noise 0.003 rad, relay amplitude 0.3,
// limit cycles of 0.13-0.23 rad).
TEST(IdentCommand, FsfEstimateCoversTheDesignedSpecLoop) {
  const std::string gains = gains_file(kRollGains);
  const std::string record = temp_path(".csv"), step = temp_path(".csv");
  const CliResult relay =
      run_cli({"relay", kSpec, "--gains", gains, "--axis", "roll", "--d", "0.3", "--eps", "0.1",
               "--duration", "20", "--noise-std", "0.003", "--seed", "1", "-o", record});
  ASSERT_EQ(relay.exit_code, 0) << relay.err;
  // N = 400 (4 s, where the designed step is within 0.4 % of 1), n = 101:
  // kept frequencies up to 78.5 rad/s, so the relay's fundamentals (5 and
  // 9 rad/s) and their odd harmonics lie inside the modelled band.
  const CliResult r = run_cli({"fsf", record, "--dt", "0.01", "--settling-s", "4", "--n", "101",
                               "--spec", kSpec, "--gains", gains, "--axis", "roll", "-o", step});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv csv = read_csv(step);
  ASSERT_EQ(csv.header, (std::vector<std::string>{"t", "step", "lower", "upper", "designed"}));
  ASSERT_EQ(csv.rows.size(), 400u);
  // The designed column is the loop's unit step, simulated here.
  const Eigen::VectorXd truth = simulate(roll_loop(kRollGains), Eigen::VectorXd::Ones(400));
  EXPECT_LT((csv.column(4) - truth).cwiseAbs().maxCoeff(), 1e-12);
  int inside = 0;
  double sq = 0.0;
  for (const auto& row : csv.rows) {
    inside += row[2] <= row[4] && row[4] <= row[3];
    sq += (row[1] - row[4]) * (row[1] - row[4]);
  }
  const double coverage = 100.0 * inside / 400.0, rms = std::sqrt(sq / 400.0);
  // Seed 1 gives 99.2 % and rms 0.024; over seeds 1-20, 19 records reach
  // >= 97.5 % and one 86.8 % (the errors of g_m are correlated across m,
  // so a record is nearly one draw), rms 0.002-0.024.
  const std::string figures = fmt::format(
      "within +-2 sigma of the design at {:.1f} % of 400 samples, rms {:.4f}", coverage, rms);
  EXPECT_GE(coverage, 90.0) << figures;
  EXPECT_LT(rms, 0.03) << figures;
  std::printf("%s\n", figures.c_str());

  // The JSON says which design it is.
  const CliResult j = run_cli({"fsf", record, "--dt", "0.01", "--settling-s", "4", "--n", "101",
                               "--spec", kSpec, "--gains", gains, "--axis", "roll", "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["designed"]["spec"], kSpec);
  EXPECT_EQ(doc["designed"]["axis"], "roll");
  EXPECT_EQ(doc["designed"]["model"], "nominal");
  EXPECT_NEAR(doc["designed"]["dc_gain"].get<double>(), 1.0, 1e-9);  // integral action
  EXPECT_EQ(doc["step"]["designed"].size(), 400u);
}

TEST(IdentCommand, FsfBadRecordsAreExitTwoWithTheLineAndWriteNothing) {
  std::string good = "t,u,y\n";
  for (int k = 0; k < 50; ++k) good += fmt::format("{:g},{},0\n", k / 100.0, k % 7 < 3 ? 1 : -1);
  struct Case {
    std::string name, text, message;  // message after "<file>:"
  };
  std::string non_monotone = good, nan = good;
  non_monotone.replace(non_monotone.find("\n0.2,"), 5, "\n0.19,");  // line 22 repeats t = 0.19
  nan.replace(nan.find("\n0.3,1,0"), 8, "\n0.3,1,nan");
  const std::vector<Case> cases = {
      {"missing header", "0,1,0\n0.01,1,0\n", "1: header has no column 't'"},
      {"non-monotone time", non_monotone, "22: t = 0.19 does not increase (previous t = 0.19)"},
      {"NaN", nan, "32: column 'y': nan is not a finite number"},
      {"too few samples", good, "51: the record ends after 50 samples; N = 40"},
  };
  for (const Case& c : cases) {
    const std::string file = write_temp_file(c.text, ".csv");
    const std::string out = temp_path(".csv");
    const CliResult r = run_cli({"fsf", file, "--dt", "0.01", "--settling-s", "0.4", "--n", "5",
                                 "--spec", kSpec, "--axis", "roll", "-o", out});
    EXPECT_EQ(r.exit_code, 2) << c.name << "\n" << r.err;
    EXPECT_NE(r.err.find(file + ":" + c.message), std::string::npos) << c.name << "\n" << r.err;
    EXPECT_FALSE(file_exists(out)) << c.name;
  }
}

TEST(IdentCommand, FsfSpecOptionsAreCheckedBeforeTheRecord) {
  const std::string record = write_temp_file("t,u,y\n0,1,0\n", ".csv");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--spec", kSpec, "--axis", "yaww"},
       "--axis 'yaww': the spec has no such axis (did you mean 'yaw'?)"},
      {{"--axis", "roll"}, "--gains, --axis and --model name a loop of --spec: give --spec too"},
      {{"--spec", kSpec, "--axis", "roll", "--design-model", "models/r50-hover.yaml"},
       "--spec and --design-model both give a design: give one"},
  };
  for (const Case& c : cases) {
    const std::string out = temp_path(".csv");
    std::vector<std::string> args = {"fsf", record, "--dt", "0.01", "--settling-s", "1", "-o", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << c.message << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(file_exists(out));
  }
}

}  // namespace
}  // namespace aerotune::testing
