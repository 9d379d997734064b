// aerotune simulate, run as a user would: the CSV's columns and rows, its
// sample rows against the exact discrete closed loop computed here from the
// same spec (an independent path: Architecture::closed_loop, no CVODE, no
// DiscreteController), the JSON metrics, and bad input refused with exit 2
// and nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/lti/simulate.hpp"
#include "aerotune/lti/step_metrics.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/sim/actuator_excitation.hpp"
#include "cli/run_cli.hpp"

namespace aerotune::testing {
namespace {

const char* kSpec = "specs/r50-inner-loop.yaml";

std::string source(const std::string& relative) {
  return std::string(AEROTUNE_SOURCE_DIR) + "/" + relative;
}

bool exists(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f != nullptr) std::fclose(f);
  return f != nullptr;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  return out;
}

struct Csv {
  std::vector<std::string> header;
  Eigen::MatrixXd rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<int>(it - header.begin());
  }
};

Csv read_csv(const std::string& path) {
  const std::vector<std::string> lines = lines_of(read_text_file(path));
  Csv csv;
  if (lines.empty()) return csv;
  csv.header = split(lines[0]);
  csv.rows.resize(static_cast<Eigen::Index>(lines.size()) - 1,
                  static_cast<Eigen::Index>(csv.header.size()));
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = split(lines[i]);
    EXPECT_EQ(f.size(), csv.header.size()) << "line " << i + 1;
    for (std::size_t c = 0; c < f.size() && c < csv.header.size(); ++c)
      csv.rows(static_cast<Eigen::Index>(i) - 1, static_cast<Eigen::Index>(c)) = std::stod(f[c]);
  }
  return csv;
}

// The CSV header is a contract: every column, in order, units in brackets.
const char* kHeader =
    "t[s],roll.cmd[rad],roll.w_tc,pitch.cmd[rad],pitch.w_tc,yaw.cmd[rad],yaw.w_tc,heave.cmd[ft/s],"
    "roll.ref[rad],roll.rate_ref_cf[rad/s],pitch.ref[rad],pitch.rate_ref_cf[rad/s],yaw.ref[rad],"
    "yaw.rate_ref_cf[rad/s],heave.ref[ft/s],"
    "phi[rad],theta[rad],psi[rad],hdot[ft/s],p[rad/s],q[rad/s],r[rad/s],"
    "roll.u_cmd[1],pitch.u_cmd[1],yaw.u_cmd[1],heave.u_cmd[1],dlat[1],dlon[1],dped[1],dcol[1],"
    "roll.pid.xI,pitch.pid.xI,yaw.pid.xI,heave.pi.xI";

TEST(SimulateCommand, RollDoubletCsvHeaderAndRows) {
  const std::string out = temp_path(".csv");
  const CliResult r = run_cli({"simulate", kSpec, "--manoeuvre", "doublet", "--axis", "roll",
                               "--amplitude-deg", "15", "--duration", "4", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no --gains given: simulating the spec's start values"), std::string::npos)
      << r.err;
  const std::vector<std::string> lines = lines_of(read_text_file(out));
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], kHeader);
  // 4 s / 0.01 s = 400 sample intervals of 10 rows, and the last sample's row.
  EXPECT_EQ(lines.size(), 1u + 400u * 10u + 1u);
  const Csv csv = read_csv(out);
  std::remove(out.c_str());
  const int cmd = csv.column("roll.cmd[rad]");
  const double a = 15.0 * kPi / 180.0;
  EXPECT_EQ(csv.rows(4000, 0), 4.0);
  EXPECT_NEAR(csv.rows(55, 0), 0.055, 1e-15);
  EXPECT_EQ(csv.rows(999, cmd), 0.0);
  EXPECT_EQ(csv.rows(1000, cmd), a);  // +15 deg from 1 s
  EXPECT_EQ(csv.rows(2000, cmd), -a);
  EXPECT_EQ(csv.rows(3000, cmd), 0.0);
  // phi follows: up during the first pulse, down during the second.
  const int phi = csv.column("phi[rad]");
  EXPECT_GT(csv.rows(2000, phi), 0.25 * a);
  EXPECT_LT(csv.rows(3000, phi), csv.rows(2000, phi) - 0.25 * a);
}

// The sample rows against the exact ZOH closed loop of the same spec and
// gains (a gains file here, so --gains is exercised), for a doublet small
// enough that nothing saturates. The CLI integrates the continuous models
// with CVODE; at the default rtol 1e-8 the error accumulated over 350
// restarts reaches ~3e-6 on the small cross-axis signals, so the test asks
// for tight tolerances.
TEST(SimulateCommand, SampleRowsMatchExactDiscreteClosedLoop) {
  const TuningSpec spec = load_tuning_spec(source(kSpec));
  Architecture arch = build_architecture(spec);
  arch.set_parameter(arch.parameter_index("roll.kP"), 0.4);
  arch.set_parameter(arch.parameter_index("roll.c"), 0.05);
  const std::string gains =
      write_temp_file(format_gains_file(gains_from_architecture(arch)), ".yaml");
  const std::string out = temp_path(".csv");
  const CliResult r = run_cli({"simulate",
                               kSpec,
                               "--gains",
                               gains,
                               "--manoeuvre",
                               "doublet",
                               "--axis",
                               "roll",
                               "--amplitude-deg",
                               "0.5",
                               "--duration",
                               "3.5",
                               "--points-per-sample",
                               "4",
                               "--rtol",
                               "1e-11",
                               "--atol",
                               "1e-13",
                               "-o",
                               out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("start values"), std::string::npos) << r.err;
  const Csv csv = read_csv(out);
  std::remove(out.c_str());
  std::remove(gains.c_str());
  const int samples = 351;
  ASSERT_EQ(csv.rows.rows(), (samples - 1) * 4 + 1);

  const Diagram& d = arch.diagram();
  const double a = 0.5 * kPi / 180.0;
  Eigen::MatrixXd exo = Eigen::MatrixXd::Zero(samples, d.inputs.size());
  for (int k = 100; k < 300; ++k) exo(k, 0) = k < 200 ? a : -a;  // roll.cmd is input 0
  const std::vector<std::string> watch = {"roll.ref",   "roll.rate_ref_cf", "phi",  "theta",
                                          "p",          "roll.u_cmd",       "dlat", "dlon",
                                          "pitch.u_cmd"};
  const SimulationResult lin = simulate(arch.closed_loop(0, d.inputs, watch), exo);
  const std::vector<std::string> columns = {
      "roll.ref[rad]", "roll.rate_ref_cf[rad/s]", "phi[rad]", "theta[rad]",
      "p[rad/s]",      "roll.u_cmd[1]",           "dlat[1]",  "dlon[1]",
      "pitch.u_cmd[1]"};
  for (std::size_t w = 0; w < watch.size(); ++w) {
    const int c = csv.column(columns[w]);
    Eigen::VectorXd got(samples);
    for (int k = 0; k < samples; ++k) got(k) = csv.rows(4 * k, c);
    const double scale = lin.y.col(w).cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 1e-9) << watch[w] << ": the doublet must excite it";
    EXPECT_LT((got - lin.y.col(w)).cwiseAbs().maxCoeff(), 1e-6 * scale) << watch[w];
  }
  EXPECT_LT(csv.rows.col(csv.column("dlat[1]")).cwiseAbs().maxCoeff(), 1.0);  // unsaturated
}

// --excitation: excite's doublet added at dlat, flown as an identification
// flight; the sample rows against the exact discrete closed loop of the
// architecture with the excitation input (Architecture::closed_loop of
// with_actuator_excitations, no CVODE, no DiscreteController).
TEST(SimulateCommand, ExcitationAtAnActuatorMatchesTheExactClosedLoop) {
  const std::string signal = temp_path(".csv");
  ASSERT_EQ(run_cli({"excite", "doublet", "--amplitude", "0.01", "--dt", "0.5", "--start-s", "1",
                     "--name", "dlat_sid", "-o", signal})
                .exit_code,
            0);
  const std::string out = temp_path(".csv");
  const CliResult r = run_cli({"simulate", kSpec, "--excitation", signal, "--duration", "4",
                               "--points-per-sample", "2", "--rtol", "1e-11", "--atol", "1e-13",
                               "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv csv = read_csv(out);
  std::remove(out.c_str());
  const int samples = 401;
  ASSERT_EQ(csv.rows.rows(), (samples - 1) * 2 + 1);

  const TuningSpec spec = load_tuning_spec(source(kSpec));
  const Architecture arch = with_actuator_excitations(build_architecture(spec), {{"dlat", "dlat_sid"}});
  const Diagram& d = arch.diagram();
  const auto sid = std::find(d.inputs.begin(), d.inputs.end(), "dlat_sid") - d.inputs.begin();
  ASSERT_LT(sid, static_cast<long>(d.inputs.size()));
  Eigen::MatrixXd exo = Eigen::MatrixXd::Zero(samples, d.inputs.size());
  for (int k = 100; k < 200; ++k) exo(k, sid) = k < 150 ? 0.01 : -0.01;
  const std::vector<std::string> watch = {"dlat_sid", "dlat", "p", "phi", "dlon"};
  const SimulationResult lin = simulate(arch.closed_loop(0, d.inputs, watch), exo);
  const std::vector<std::string> columns = {"dlat_sid", "dlat[1]", "p[rad/s]", "phi[rad]",
                                            "dlon[1]"};
  for (std::size_t w = 0; w < watch.size(); ++w) {
    const int c = csv.column(columns[w]);
    Eigen::VectorXd got(samples);
    for (int k = 0; k < samples; ++k) got(k) = csv.rows(2 * k, c);
    const double scale = lin.y.col(w).cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 1e-9) << watch[w] << ": the doublet must excite it";
    EXPECT_LT((got - lin.y.col(w)).cwiseAbs().maxCoeff(), 1e-6 * scale) << watch[w];
  }

  // A column that names no actuator: its line, the nearest name, nothing written.
  const std::string bad = write_temp_file("t[s],dlt_sid[1]\n0,0\n0.01,0.1\n", ".csv");
  const std::string none = temp_path(".csv");
  const CliResult e = run_cli({"simulate", kSpec, "--excitation", bad, "-o", none});
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find(bad + ":1: column 'dlt_sid': no actuator 'dlt'"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("did you mean 'dlat'"), std::string::npos) << e.err;
  EXPECT_FALSE(exists(none));
  std::remove(bad.c_str());
  std::remove(signal.c_str());
}

// --json: the contract's fields; t90 of a small step equals the exact
// closed loop's (samples only, so both interpolate between the same points).
TEST(SimulateCommand, JsonMetricsOfASmallStep) {
  const CliResult r =
      run_cli({"simulate", kSpec, "--manoeuvre", "step", "--axis", "roll", "--amplitude-deg", "1",
               "--start-s", "0.5", "--duration", "4", "--points-per-sample", "1", "--rtol", "1e-11",
               "--atol", "1e-13", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"t90_s", "overshoot_pct", "settling_time_s", "peak_actuator", "largest_actuator",
        "time_saturated_s", "actuators", "cross_coupling", "notes", "first_step"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  ASSERT_TRUE(j["t90_s"].is_number()) << j.dump(2);
  EXPECT_EQ(j["controlled"], "phi");
  EXPECT_EQ(j["unit"], "rad");
  EXPECT_NEAR(j["amplitude"].get<double>(), kPi / 180.0, 1e-16);
  EXPECT_EQ(j["time_saturated_s"].get<double>(), 0.0);
  ASSERT_EQ(j["actuators"].size(), 4u);
  for (const auto& act : j["actuators"]) {
    for (const char* key : {"name", "command", "lower", "upper", "peak_fraction",
                            "peak_command_fraction", "time_saturated_s"}) {
      EXPECT_TRUE(act.contains(key)) << key;
    }
  }
  ASSERT_EQ(j["cross_coupling"].size(), 3u);
  EXPECT_EQ(j["cross_coupling"][0]["axis"], "pitch");
  EXPECT_TRUE(j["cross_coupling"][0].contains("peak_deg"));

  const TuningSpec spec = load_tuning_spec(source(kSpec));
  const Architecture arch = build_architecture(spec);
  const double a = kPi / 180.0;
  const Eigen::MatrixXd exo = Eigen::MatrixXd::Constant(351, 1, a);  // from the step on
  const std::vector<std::string> actuators = {"dlat", "dlon", "dped", "dcol"};
  std::vector<std::string> outputs = {"phi"};
  outputs.insert(outputs.end(), actuators.begin(), actuators.end());
  const SimulationResult lin = simulate(arch.closed_loop(0, {"roll.cmd"}, outputs), exo);
  const StepMetrics want = step_metrics(lin.t, lin.y.col(0), a);
  ASSERT_TRUE(std::isfinite(want.t90_s));
  EXPECT_NEAR(j["t90_s"].get<double>(), want.t90_s, 1e-6);
  EXPECT_NEAR(j["overshoot_pct"].get<double>(), want.overshoot_pct, 1e-4);
  // Each actuator's peak |u| (range [-1, 1]: the fraction is |u|); the
  // largest one named. With the start gains the roll step moves the pedal
  // most (yaw coupling), so this is not just the manoeuvred axis's.
  Eigen::Index largest = 0;
  const Eigen::VectorXd peaks = lin.y.rightCols(4).cwiseAbs().colwise().maxCoeff().transpose();
  peaks.maxCoeff(&largest);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(j["actuators"][i]["name"], actuators[i]);
    EXPECT_NEAR(j["actuators"][i]["peak_fraction"].get<double>(), peaks(i), 1e-6 * peaks(i))
        << actuators[i];
  }
  EXPECT_EQ(j["largest_actuator"], actuators[largest]);
  EXPECT_NEAR(j["peak_actuator"].get<double>(), peaks(largest), 1e-6 * peaks(largest));
  EXPECT_NEAR(j["first_step"]["time_s"].get<double>(), 0.5, 1e-12);
}

// A doublet whose first pulse is too short to reach 90 %: null with a note,
// never a number.
TEST(SimulateCommand, UnreachedTimesAreNullWithANote) {
  const CliResult r = run_cli({"simulate", kSpec, "--manoeuvre", "doublet", "--axis", "heave",
                               "--amplitude", "1", "--step-s", "0.05", "--start-s", "0.2",
                               "--duration", "1", "--points-per-sample", "1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["unit"], "ft/s");
  EXPECT_TRUE(j["t90_s"].is_null()) << j.dump(2);
  EXPECT_TRUE(j["settling_time_s"].is_null());
  bool noted = false;
  for (const auto& n : j["notes"]) noted = noted || n.get<std::string>().rfind("t90_s:", 0) == 0;
  EXPECT_TRUE(noted) << j["notes"].dump();
  ASSERT_EQ(j["cross_coupling"].size(), 3u);
  EXPECT_EQ(j["cross_coupling"][0]["axis"], "roll");
  EXPECT_TRUE(j["cross_coupling"][0].contains("peak_deg"));  // roll is an angle
}

// A command table on the roll axis: the command column at the samples is
// the table linearly interpolated.
TEST(SimulateCommand, CsvCommandTable) {
  const std::string table = write_temp_file("t,value\n0,0\n0.5,0\n1.0,0.02\n", ".csv");
  const std::string out = temp_path(".csv");
  const CliResult r =
      run_cli({"simulate", kSpec, "--manoeuvre", "csv", "--csv-command", table, "--axis", "roll",
               "--duration", "1.5", "--points-per-sample", "1", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv csv = read_csv(out);
  std::remove(out.c_str());
  std::remove(table.c_str());
  ASSERT_EQ(csv.rows.rows(), 151);
  const int cmd = csv.column("roll.cmd[rad]");
  for (int k = 0; k <= 150; ++k) {
    const double t = 0.01 * k;
    const double want = t <= 0.5 ? 0.0 : (t >= 1.0 ? 0.02 : 0.04 * (t - 0.5));
    ASSERT_NEAR(csv.rows(k, cmd), want, 1e-15) << "t = " << t;
  }
}

// --rate-limit NAME=R bounds the change of that actuator per sample to R Ts
// and leaves the others free.
TEST(SimulateCommand, RateLimitBoundsTheNamedActuator) {
  const std::string out = temp_path(".csv");
  const CliResult r = run_cli({"simulate", kSpec, "--axis", "roll", "--amplitude-deg", "15",
                               "--start-s", "0", "--duration", "1", "--points-per-sample", "1",
                               "--rate-limit", "dlat=0.1", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv csv = read_csv(out);
  std::remove(out.c_str());
  ASSERT_EQ(csv.rows.rows(), 101);
  const Eigen::VectorXd dlat = csv.rows.col(csv.column("dlat[1]"));
  const double step = (dlat.tail(100) - dlat.head(100)).cwiseAbs().maxCoeff();
  EXPECT_LE(step, 0.1 * 0.01 + 1e-15);
  EXPECT_GE(step, 0.1 * 0.01 - 1e-12);  // the limit was active
  // The command before the limit moves faster than the limit allows.
  const Eigen::VectorXd cmd = csv.rows.col(csv.column("roll.u_cmd[1]"));
  EXPECT_GT((cmd.tail(100) - cmd.head(100)).cwiseAbs().maxCoeff(), 0.1 * 0.01);
}

struct BadCase {
  std::vector<std::string> args;
  std::string message;
};

// Bad input: exit 2, a message naming the problem, and the output file
// untouched (here it does not exist before and must not exist after).
void expect_refused(const std::vector<BadCase>& cases) {
  for (const auto& c : cases) {
    const std::string out = temp_path(".csv");
    std::vector<std::string> args = {"simulate", kSpec, "-o", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << c.message << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(exists(out)) << c.message;
    std::remove(out.c_str());
  }
}

TEST(SimulateCommand, BadAxisModelOrAmplitudeIsExitTwoAndWritesNothing) {
  expect_refused({
      {{"--axis", "rol", "--amplitude-deg", "5"},
       "--axis 'rol': the spec has no such axis (did you mean 'roll'?)"},
      {{"--axis", "heave", "--amplitude-deg", "5"},
       "--amplitude-deg: axis 'heave' does not control an angle"},
      {{"--axis", "roll", "--model", "nominl", "--amplitude-deg", "5"},
       "(did you mean 'nominal'?)"},
      {{"--axis", "roll"}, "needs an amplitude"},
      {{"--axis", "roll", "--amplitude-deg", "5", "--gains", "no-such-gains.yaml"},
       "no-such-gains.yaml"},
  });
}

TEST(SimulateCommand, BadManoeuvreOrOptionsIsExitTwoAndWritesNothing) {
  expect_refused({
      {{"--axis", "roll", "--manoeuvre", "dublet", "--amplitude-deg", "5"},
       "(did you mean 'doublet'?)"},
      {{"--axis", "roll", "--manoeuvre", "csv"}, "--manoeuvre csv needs --csv-command FILE"},
      {{"--axis", "roll", "--amplitude-deg", "5", "--rate-limit", "dlatt=2"},
       "(did you mean 'dlat'?)"},
      {{"--axis", "roll", "--amplitude-deg", "5", "--rate-limit", "0"}, "is not a positive number"},
      {{"--axis", "roll", "--amplitude-deg", "5", "--points-per-sample", "0"}, "points_per_sample"},
  });
}

}  // namespace
}  // namespace aerotune::testing
