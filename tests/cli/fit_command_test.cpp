// aerotune fit run as a user would: the shipped R-50 structure fitted to
// responses in the folder format `frf` writes (the model's own, with
// noise of a known level), the JSON the issue spells out, the model file
// written (read by `model info` and tuned by `tune`), records for the time
// stage and the time-domain match, and each bad structure's exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aerotune/ident/excitation.hpp"
#include "aerotune/ident/record_simulation.hpp"
#include "cli/run_cli.hpp"
#include "ident/r50_structure.hpp"

namespace aerotune::testing {
namespace {

namespace fs = std::filesystem;

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The structure's pairs at the published values, 0.1 dB of noise, as
// `frf -o DIR` writes them; with `hold_s`, the lag of a hold of that
// sample time added (180 f T deg).
std::string write_frf_folder(double hold_s) {
    const std::string d = temp_path("-frf");
    fs::create_directories(d);
    std::vector<MeasuredResponse> data = r50_exact_data(r50_published_values(), 60, 0.9);
    add_noise(data, 0.1, 0.01745, 5);
    for (MeasuredResponse& r : data) {
      for (std::size_t k = 0; k < r.hz.size(); ++k) r.phase_deg[k] -= 180.0 * r.hz[k] * hold_s;
      std::ofstream out(d + "/" + r.input + "-to-" + r.output + ".csv");
      out << "hz,mag_db,phase_deg,coherence,re,im,random_error\n";
      for (std::size_t k = 0; k < r.hz.size(); ++k) {
        const double mag = std::pow(10.0, r.mag_db[k] / 20.0), ph = r.phase_deg[k] * M_PI / 180.0;
        out << number(r.hz[k]) << "," << number(r.mag_db[k]) << "," << number(r.phase_deg[k]) << ","
            << number(r.coherence[k]) << "," << number(mag * std::cos(ph)) << "," << number(mag * std::sin(ph))
            << ",0.05\n";
      }
    }
    return d;
}

std::string frf_folder() {
  static const std::string dir = write_frf_folder(0.0);
  return dir;
}

std::string structure_text() { return read_text_file(r50_source_path("models/r50-hover.structure.yaml")); }

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

int line_of(const std::string& text, const std::string& what) {
  const std::size_t at = text.find(what);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

TEST(FitCommand, FitsTheR50StructureAndWritesAModelThatModelInfoAndTuneRead) {
  const std::string model = temp_path(".yaml");
  const CliResult r = run_cli({"fit", "models/r50-hover.structure.yaml", "--frf", frf_folder(), "-o", model, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(r.out);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"parameters", "cost", "correlated", "time_domain"}));
  const Eigen::VectorXd truth = r50_published_values();
  const ParametricStateSpace& s = *r50_structure().model.parametric;
  ASSERT_EQ(j["parameters"].size(), static_cast<std::size_t>(s.num_parameters()));
  for (const char* name : {"Lb", "Ma", "tau_f", "Zw", "Nr", "Zcol", "Nped", "Blat", "Alon"}) {
    const auto& p = j["parameters"][name];
    std::vector<std::string> fields;
    for (const auto& [k, v] : p.items()) fields.push_back(k);
    EXPECT_EQ(fields, (std::vector<std::string>{"value", "cr_bound", "insensitivity", "free"}));
    EXPECT_TRUE(p["free"].get<bool>());
    const double cr = p["cr_bound"].get<double>();
    EXPECT_GT(cr, 0.0) << name;
    EXPECT_LT(cr, 0.2 * std::abs(truth[s.parameter_index(name)])) << name;
    EXPECT_LT(std::abs(p["value"].get<double>() - truth[s.parameter_index(name)]), 4.0 * cr) << name;
  }
  EXPECT_FALSE(j["parameters"]["Kr"]["free"].get<bool>());
  EXPECT_TRUE(j["parameters"]["Kr"]["cr_bound"].is_null());
  EXPECT_EQ(j["cost"].size(), 13u);  // 12 pairs and the average
  EXPECT_LT(j["cost"]["average"].get<double>(), 10.0);
  EXPECT_TRUE(j["cost"].contains("dlat-to-p"));
  EXPECT_TRUE(j["time_domain"].empty());
  EXPECT_TRUE(j["correlated"].is_array());

  // The model file: parametric, sd = CR bound, Padé states for the delays.
  const CliResult info = run_cli({"model", "info", model, "--json"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const nlohmann::json mi = nlohmann::json::parse(info.out);
  EXPECT_TRUE(mi["parametric"].get<bool>());
  EXPECT_EQ(mi["states"].size(), 14u + 4u * 2u);
  const std::string text = read_text_file(model);
  EXPECT_NE(text.find("fit_cost_average"), std::string::npos);
  EXPECT_NE(text.find("sd: " + number(j["parameters"]["Lb"]["cr_bound"].get<double>()).substr(0, 6)),
            std::string::npos);

  // tune reads it: the reference spec on the fitted model alone.
  std::string spec = read_text_file(r50_source_path("specs/r50-inner-loop.yaml"));
  spec = replaced(spec, "  - {name: nominal, file: ../models/r50-hover.yaml}\n", "  - {name: nominal, file: " + model + "}\n");
  spec = replaced(spec, "  - {name: soft-rotor, file: ../models/r50-hover-soft-rotor.yaml}", "");
  spec = replaced(spec, "  - {name: stiff-rotor, file: ../models/r50-hover-stiff-rotor.yaml}", "");
  const std::string spec_path = write_temp_file(spec, ".yaml");
  const CliResult tune = run_cli({"tune", spec_path, "--starts", "1", "--quiet", "-o", temp_path(".gains.yaml"), "--json"});
  ASSERT_EQ(tune.exit_code, 0) << tune.err;
  EXPECT_TRUE(nlohmann::json::parse(tune.out)["feasible"].get<bool>());
}

TEST(FitCommand, HoldSTakesTheHoldsLagOutOfTheMeasuredPhase) {
  const std::string held = write_frf_folder(0.01);
  for (const double hold : {0.0, 0.01}) {
    const CliResult r = run_cli({"fit", "models/r50-hover.structure.yaml", "--frf", held, "--hold-s",
                                 number(hold), "-o", temp_path(".yaml"), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    // The truth's delays are 10 ms; the hold adds 5 ms unless taken out.
    const double expected = hold > 0.0 ? 0.01 : 0.015;
    for (const char* tau : {"tau_lat", "tau_lon", "tau_ped", "tau_col"}) {
      EXPECT_NEAR(j["parameters"][tau]["value"].get<double>(), expected,
                  4.0 * j["parameters"][tau]["cr_bound"].get<double>()) << tau << " hold " << hold;
    }
  }
  EXPECT_EQ(run_cli({"fit", "models/r50-hover.structure.yaml", "--frf", held, "--hold-s", "-1", "-o",
                     temp_path(".yaml")}).exit_code, 2);
}

// A 3211 on the cyclics, the published model flown from rest, sampled at 50 Hz.
std::string record_file() {
  const FitModel model = r50_fit_model();
  ExcitationOptions o;
  o.kind = ExcitationKind::k3211;
  o.pulse_width_s = 0.5;
  o.amplitude = {0.05, 0.04};
  o.rate_hz = 50.0;
  o.end_s = 4.0;
  const Excitation e = make_excitation({"dlat", "dlon"}, o);
  TimeRecord rec;
  rec.sample_time = 0.02;
  rec.inputs = Eigen::MatrixXd::Zero(e.t.size(), 4);
  rec.inputs.leftCols(2) = e.signals;
  const std::vector<std::string> outputs = {"p", "q", "phi", "theta"};
  const Eigen::MatrixXd y = simulate_record(model, r50_published_values(), rec, outputs);
  std::string csv = "t[s],dlat,dlon,dped,dcol,p,q,phi,theta\n";
  for (Eigen::Index k = 0; k < e.t.size(); ++k) {
    csv += number(0.02 * k);
    for (int c = 0; c < 4; ++c) csv += "," + number(rec.inputs(k, c));
    for (int c = 0; c < 4; ++c) csv += "," + number(y(k, c));
    csv += "\n";
  }
  return write_temp_file(csv, ".csv");
}

TEST(FitCommand, RecordsFitTheTimeStageAndReportTheMatch) {
  // Blon, a small coupling, to the records; the rest to the responses
  // without the pair it shows in most (held at its start there, it would
  // bias the others, which the time stage then holds).
  std::string text = replaced(structure_text(), "  Blon: {value: 0.01035}", "  Blon: {value: 0.01035, stage: time}");
  text = replaced(text, "  - {input: dlon, output: p, from_hz: 0.1, to_hz: 5.0}\n", "");
  const std::string structure = write_temp_file(text, ".yaml");
  const std::string model = temp_path(".yaml");
  const CliResult r = run_cli({"fit", structure, "--frf", frf_folder(), "--records", record_file(), "-o", model, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double blon = j["parameters"]["Blon"]["value"].get<double>();
  EXPECT_NEAR(blon, 0.0138, 0.1 * 0.0138) << j["parameters"]["Blon"].dump();  // from 0.01035, 25 % off
  EXPECT_TRUE(std::isfinite(j["parameters"]["Blon"]["cr_bound"].get<double>()));
  for (const char* o : {"p", "q", "phi", "theta"}) {
    ASSERT_TRUE(j["time_domain"].contains(o)) << o;
    EXPECT_LT(j["time_domain"][o]["tic"].get<double>(), 0.05) << o;
    EXPECT_GE(j["time_domain"][o]["rms"].get<double>(), 0.0) << o;
  }
  const std::string written = read_text_file(model);
  EXPECT_NE(written.find("fit_tic_phi"), std::string::npos);
  EXPECT_NE(written.find("stage: time"), std::string::npos);
}

void expect_bad_structure(const std::string& text, const std::string& expected) {
  const std::string structure = write_temp_file(text, ".yaml");
  const CliResult r = run_cli({"fit", structure, "--frf", frf_folder(), "-o", temp_path(".yaml")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(structure + ":" + expected), std::string::npos) << r.err << "\nexpected: " << expected;
}

TEST(FitCommand, BadStructuresExitTwoWithFileAndLine) {
  const std::string good = structure_text();
  // A parameter used but not declared.
  const std::string undeclared = replaced(good, "[Lu, Lv, 0.0, 0.0, 0.0, 0.0, 0.0, Lb,", "[Lu, Lv, 0.0, 0.0, 0.0, 0.0, 0.0, Lbb,");
  expect_bad_structure(undeclared, std::to_string(line_of(undeclared, "Lbb")) +
                                       ": A: row 3, column 8: unknown parameter 'Lbb' (did you mean 'Lb'?)");
  // A pair whose data is missing from the folder.
  const std::string missing = replaced(good, "  - {input: dlat, output: r, from_hz: 0.1, to_hz: 5.0}",
                                       "  - {input: dped, output: p, from_hz: 0.1, to_hz: 5.0}");
  expect_bad_structure(missing, std::to_string(line_of(missing, "{input: dped, output: p")) +
                                    ": pairs[11]: no measured response for dped -> p");
  // A matrix of the wrong size: a row short.
  const std::string wrong = replaced(good, "  - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]  # psi'\n", "");
  // (at the matrix's first row, the line after "A:")
  expect_bad_structure(wrong, std::to_string(line_of(wrong, "\nA:") + 2) + ": A: has 13 rows, expected 14");
  // An unknown output in a pair, with the nearest name.
  const std::string output = replaced(good, "{input: dlat, output: p,", "{input: dlat, output: pp,");
  expect_bad_structure(output, std::to_string(line_of(output, "output: pp")) +
                                   ": pairs[0].output: the model has no output 'pp' (did you mean 'p'?)");
}

}  // namespace
}  // namespace aerotune::testing
