// aerotune model info | freqresp, run as a user runs them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aerotune/lti/analysis.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/io/model_file.hpp"
#include "cli/run_cli.hpp"
#include "support/reference_problem.hpp"
#include "support/structural_modes.hpp"

namespace aerotune {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::lines_of;
using testing::run_cli;

const char* const kModel = "models/r50-hover.yaml";

Model nominal() { return load_model_file(std::string(AEROTUNE_SOURCE_DIR) + "/" + kModel); }

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

struct CsvRow {
  double hz, mag_db, phase_deg, re, im;
};

std::vector<CsvRow> parse_freqresp_csv(const std::string& text) {
  const auto lines = lines_of(text);
  EXPECT_FALSE(lines.empty());
  std::vector<CsvRow> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto f = split_csv(lines[i]);
    EXPECT_EQ(f.size(), 5u) << lines[i];
    if (f.size() != 5) continue;
    rows.push_back({std::stod(f[0]), std::stod(f[1]), std::stod(f[2]), std::stod(f[3]),
                    std::stod(f[4])});
  }
  return rows;
}

bool has_pole_near(const nlohmann::json& poles, double re, double im, double tol) {
  for (const auto& p : poles) {
    if (std::abs(p["re"].get<double>() - re) <= tol && std::abs(p["im"].get<double>() - im) <= tol) {
      return true;
    }
  }
  return false;
}

TEST(ModelInfo, JsonReportsThePublishedPolesAndStability) {
  const auto r = run_cli({"model", "info", kModel, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["name"], "r50-hover");
  EXPECT_EQ(j["file"], kModel);
  EXPECT_EQ(j["metadata"]["vehicle"], "Yamaha R-50");
  EXPECT_EQ(j["metadata"]["condition"], "hover");
  EXPECT_EQ(j["dims"]["states"], 14);
  EXPECT_EQ(j["dims"]["inputs"], 4);
  EXPECT_EQ(j["dims"]["outputs"], 7);
  EXPECT_EQ(j["continuous"], true);
  EXPECT_EQ(j["inputs"][0]["name"], "dlat");
  EXPECT_EQ(j["outputs"][3]["name"], "hdot");
  EXPECT_EQ(j["outputs"][3]["unit"], "ft/s");

  const auto& poles_json = j["poles"];
  ASSERT_EQ(poles_json.size(), 14u);
  // The acceptance check: unstable pair and flapping pair.
  EXPECT_TRUE(has_pole_near(poles_json, 0.306, 0.094, 1e-3));
  EXPECT_TRUE(has_pole_near(poles_json, 0.306, -0.094, 1e-3));
  EXPECT_TRUE(has_pole_near(poles_json, -20.17, 4.70, 1e-2));
  EXPECT_TRUE(has_pole_near(poles_json, -20.17, -4.70, 1e-2));
  EXPECT_EQ(j["stable"], false);
  EXPECT_EQ(j["unstable_poles"], 2);
  EXPECT_EQ(j["boundary_poles"], 1);  // psi's integrator
  EXPECT_NEAR(j["spectral_abscissa"].get<double>(), 0.3061, 0.5e-4);

  // The printed poles are the library's, to the last bit, with wn = |s| and
  // zeta = -Re s / |s|.
  const auto expected = poles(nominal().system);
  ASSERT_EQ(expected.size(), poles_json.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& p = poles_json[i];
    EXPECT_EQ(p["re"].get<double>(), expected[i].value.real());
    EXPECT_EQ(p["im"].get<double>(), expected[i].value.imag());
    EXPECT_EQ(p["wn_rad_s"].get<double>(), expected[i].wn_rad_s);
    EXPECT_EQ(p["zeta"].get<double>(), expected[i].zeta);
    const double wn = std::hypot(p["re"].get<double>(), p["im"].get<double>());
    EXPECT_NEAR(p["wn_rad_s"].get<double>(), wn, 1e-12 * std::max(1.0, wn));
    EXPECT_NEAR(p["wn_hz"].get<double>() * 2.0 * M_PI, wn, 1e-12 * std::max(1.0, wn));
    if (wn > 1e-9) {
      EXPECT_NEAR(p["zeta"].get<double>(), -p["re"].get<double>() / wn, 1e-12);
    }
  }
}

TEST(ModelInfo, TextNamesTheModelItsSignalsAndItsModes) {
  const auto r = run_cli({"model", "info", kModel});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("Yamaha R-50"));
  EXPECT_THAT(r.out, HasSubstr("14 states, 4 inputs, 7 outputs"));
  EXPECT_THAT(r.out, HasSubstr("hdot   [ft/s]   climb rate"));
  EXPECT_THAT(r.out, HasSubstr("0.306107 ± 0.0936434j"));
  EXPECT_THAT(r.out, HasSubstr("-20.1675 ± 4.69645j"));
  EXPECT_THAT(r.out, HasSubstr("not stable: of 14 poles, 2 unstable (Re s > 0), 1 on the boundary"));
}

TEST(ModelInfo, ParametricModelListsItsParameters) {
  const auto r = run_cli({"model", "info", kModel, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["parametric"], true);
  EXPECT_TRUE(j["sample_of"].is_null());
  const auto& ps = j["parameters"];
  ASSERT_EQ(ps.size(), 40u);
  int uncertain = 0;
  for (const auto& p : ps) {
    if (p["uncertainty"].is_null()) continue;
    ++uncertain;
    EXPECT_EQ(p["uncertainty"]["kind"], "range");
    // +-20 % of the value.
    EXPECT_EQ(p["uncertainty"]["lower"].get<double>(), p["value"].get<double>() * 0.8);
    EXPECT_EQ(p["uncertainty"]["upper"].get<double>(), p["value"].get<double>() * 1.2);
  }
  EXPECT_EQ(uncertain, 3);
  EXPECT_EQ(ps[6]["name"], "Lb");
  EXPECT_EQ(ps[6]["value"].get<double>(), 166.1);
  EXPECT_TRUE(ps[6]["upper"].is_null());  // unbounded: null, not a made-up number
  const auto text = run_cli({"model", "info", kModel});
  EXPECT_THAT(text.out, HasSubstr("parameters (40, 3 uncertain)"));
  EXPECT_THAT(text.out, HasSubstr("Lb            166.1  range [132.88, 199.32]"));
  const auto sample = run_cli({"model", "info", "models/r50-hover-soft-rotor.yaml", "--json"});
  ASSERT_EQ(sample.exit_code, 0) << sample.err;
  const auto s = nlohmann::json::parse(sample.out);
  EXPECT_EQ(s["sample_of"], "models/r50-hover.yaml");
  EXPECT_EQ(s["parameters"][6]["value"].get<double>(), 166.1 * 0.8);
}

TEST(ModelInfo, JsonFileGivesTheSameReportAsYaml) {
  const auto yaml = run_cli({"model", "info", kModel, "--json"});
  const auto json = run_cli({"model", "info", "tests/fixtures/spec/r50-hover.json", "--json"});
  ASSERT_EQ(yaml.exit_code, 0) << yaml.err;
  ASSERT_EQ(json.exit_code, 0) << json.err;
  auto a = nlohmann::json::parse(yaml.out);
  auto b = nlohmann::json::parse(json.out);
  a.erase("file");
  b.erase("file");
  EXPECT_EQ(a, b);
}

TEST(ModelInfo, DiscretePoleAtTheOriginIsNullNotAMadeUpNumber) {
  // z = 0 (a one-sample delay) has s = ln(0)/Ts = -inf: no finite wn exists.
  // z = 0.5 at Ts = 0.01 s: s = ln(0.5)/0.01, wn = 100 ln 2 rad/s, zeta = 1.
  const std::string path = testing::write_temp_file(
      "format: aerotune-model/1\nname: delay\nsample_time: 0.01\nstates: [x1, x2]\n"
      "inputs: [u]\noutputs: [y]\nA: [[0, 0], [0, 0.5]]\nB: [[1], [1]]\nC: [[1, 1]]\n",
      ".yaml");
  const auto r = run_cli({"model", "info", path, "--json"});
  std::remove(path.c_str());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["continuous"], false);
  EXPECT_EQ(j["sample_time"], 0.01);
  EXPECT_EQ(j["pole_plane"], "z");
  EXPECT_EQ(j["stable"], true);
  ASSERT_EQ(j["poles"].size(), 2u);
  const auto& slow = j["poles"][0];  // sorted by wn: the finite one first
  EXPECT_EQ(slow["re"], 0.5);
  EXPECT_NEAR(slow["wn_rad_s"].get<double>(), 100.0 * std::log(2.0), 1e-12);
  EXPECT_NEAR(slow["zeta"].get<double>(), 1.0, 1e-15);
  const auto& delay = j["poles"][1];
  EXPECT_EQ(delay["re"], 0.0);
  EXPECT_TRUE(delay["wn_rad_s"].is_null());
  EXPECT_TRUE(delay["wn_hz"].is_null());
  ASSERT_FALSE(j["notes"].empty());
  EXPECT_THAT(j["notes"][0].get<std::string>(), HasSubstr("infinite natural frequency"));
}

TEST(ModelFreqresp, CsvMatchesTheEvaluatorAndTheDenseReference) {
  const auto r = run_cli({"model", "freqresp", kModel, "--from", "dlat", "--to", "p", "--hz",
                          "0.1:10:200"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 201u);
  EXPECT_EQ(lines[0], "hz,mag_db,phase_deg,re,im");
  const auto rows = parse_freqresp_csv(r.out);
  ASSERT_EQ(rows.size(), 200u);
  EXPECT_EQ(rows.front().hz, 0.1);
  EXPECT_EQ(rows.back().hz, 10.0);

  const StateSpace sys = nominal().system;
  const int in = sys.input_index("dlat"), out = sys.output_index("p");
  const FrequencyResponseEvaluator evaluator(sys);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const CsvRow& row = rows[k];
    if (k > 0) {
      EXPECT_GT(row.hz, rows[k - 1].hz);
      EXPECT_LT(row.hz / rows[k - 1].hz, 1.0235);  // 100^(1/199) = 1.02341
      EXPECT_LT(std::abs(row.phase_deg - rows[k - 1].phase_deg), 180.0) << "phase not unwrapped";
    }
    const std::complex<double> g = evaluator.at_rad_s(2.0 * M_PI * row.hz)(out, in);
    const double scale = std::abs(g);
    EXPECT_NEAR(row.re, g.real(), 1e-12 * scale) << row.hz;
    EXPECT_NEAR(row.im, g.imag(), 1e-12 * scale) << row.hz;
    const std::complex<double> dense = frequency_response_dense(sys, 2.0 * M_PI * row.hz)(out, in);
    EXPECT_NEAR(row.re, dense.real(), 1e-9 * scale) << row.hz;
    EXPECT_NEAR(row.im, dense.imag(), 1e-9 * scale) << row.hz;
    // The polar columns are the same number.
    EXPECT_NEAR(row.mag_db, 20.0 * std::log10(std::hypot(row.re, row.im)), 1e-10);
    const double wrapped = std::atan2(row.im, row.re) * 180.0 / M_PI;
    const double turns = (row.phase_deg - wrapped) / 360.0;
    EXPECT_NEAR(turns, std::round(turns), 1e-9) << row.hz;
  }
  // At low frequency the roll-rate response to lateral cyclic has almost no phase.
  EXPECT_NEAR(rows.front().phase_deg, -4.559, 0.01);
}

TEST(ModelFreqresp, RollAngleIsRollRateIntegratedWithPhaseUnwrapped) {
  // phi' = p exactly, so G_phi(jw) = G_p(jw) / (jw): magnitude / w and phase
  // 90 deg lower, which takes phi's phase past -180 deg by 10 Hz.
  const auto p = run_cli({"model", "freqresp", kModel, "--from", "dlat", "--to", "p", "--hz",
                          "0.1:10:60"});
  const auto phi = run_cli({"model", "freqresp", kModel, "--from", "dlat", "--to", "phi", "--hz",
                            "0.1:10:60"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  ASSERT_EQ(phi.exit_code, 0) << phi.err;
  const auto rp = parse_freqresp_csv(p.out);
  const auto rphi = parse_freqresp_csv(phi.out);
  ASSERT_EQ(rp.size(), 60u);
  ASSERT_EQ(rphi.size(), 60u);
  for (std::size_t k = 0; k < rp.size(); ++k) {
    const double w = 2.0 * M_PI * rp[k].hz;
    EXPECT_NEAR(rphi[k].mag_db, rp[k].mag_db - 20.0 * std::log10(w), 1e-9) << rp[k].hz;
    EXPECT_NEAR(rphi[k].phase_deg, rp[k].phase_deg - 90.0, 1e-9) << rp[k].hz;
    if (k > 0) {
      EXPECT_LT(std::abs(rphi[k].phase_deg - rphi[k - 1].phase_deg), 180.0);
    }
  }
  EXPECT_LT(rphi.back().phase_deg, -180.0);
  EXPECT_GT(rphi.back().phase_deg, -360.0);
}

TEST(ModelFreqresp, SingleFrequencyAndList) {
  const auto one = run_cli({"model", "freqresp", kModel, "--from", "dlat", "--to", "p", "--hz", "1"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto rows = parse_freqresp_csv(one.out);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].hz, 1.0);

  const auto list =
      run_cli({"model", "freqresp", kModel, "--from", "dlon", "--to", "q", "--hz", "1,2,5"});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  const auto list_rows = parse_freqresp_csv(list.out);
  ASSERT_EQ(list_rows.size(), 3u);
  EXPECT_EQ(list_rows[0].hz, 1.0);
  EXPECT_EQ(list_rows[1].hz, 2.0);
  EXPECT_EQ(list_rows[2].hz, 5.0);
}

TEST(ModelFreqresp, JsonCarriesTheSameNumbersAsCsv) {
  const std::vector<std::string> args = {"model", "freqresp", kModel, "--from", "dcol",
                                         "--to",  "hdot",     "--hz", "0.05:20:7"};
  const auto csv = run_cli(args);
  auto json_args = args;
  json_args.push_back("--json");
  const auto json = run_cli(json_args);
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto rows = parse_freqresp_csv(csv.out);
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["from"], "dcol");
  EXPECT_EQ(j["to"], "hdot");
  EXPECT_EQ(j["to_unit"], "ft/s");
  ASSERT_EQ(j["points"].size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& p = j["points"][k];
    EXPECT_EQ(p["hz"].get<double>(), rows[k].hz);
    EXPECT_EQ(p["mag_db"].get<double>(), rows[k].mag_db);
    EXPECT_EQ(p["phase_deg"].get<double>(), rows[k].phase_deg);
    EXPECT_EQ(p["re"].get<double>(), rows[k].re);
    EXPECT_EQ(p["im"].get<double>(), rows[k].im);
  }
  EXPECT_TRUE(j["notes"].empty());
}

TEST(ModelFreqresp, ChannelWithNoPathIsExactlyZeroAndSaysSo) {
  // Pedal reaches yaw and heave but not roll (Lw = 0, nothing feeds r into p).
  const auto r =
      run_cli({"model", "freqresp", kModel, "--from", "dped", "--to", "phi", "--hz", "1,3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1], "1,-inf,nan,0,0");
  EXPECT_EQ(lines[2], "3,-inf,nan,0,0");
  EXPECT_THAT(r.err, HasSubstr("note: the input does not reach the output"));
  const auto j = nlohmann::json::parse(
      run_cli({"model", "freqresp", kModel, "--from", "dped", "--to", "phi", "--hz", "1", "--json"})
          .out);
  EXPECT_TRUE(j["points"][0]["mag_db"].is_null());
  EXPECT_TRUE(j["points"][0]["phase_deg"].is_null());
  EXPECT_EQ(j["points"][0]["re"], 0.0);
  EXPECT_EQ(j["notes"].size(), 1u);
  // A channel that is reached is not mistaken for zero.
  const auto reached =
      run_cli({"model", "freqresp", kModel, "--from", "dped", "--to", "hdot", "--hz", "1"});
  EXPECT_EQ(parse_freqresp_csv(reached.out).size(), 1u);
  EXPECT_GT(parse_freqresp_csv(reached.out)[0].mag_db, -100.0);
}

TEST(ModelFreqresp, OutputFileIsWrittenAtomically) {
  namespace fs = std::filesystem;
  const fs::path dir = testing::temp_path(".d");
  fs::create_directory(dir);
  const std::string target = (dir / "out.csv").string();
  const auto r = run_cli({"model", "freqresp", kModel, "--from", "dlat", "--to", "p", "--hz",
                          "0.1:10:20", "-o", target});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  const std::string written = testing::read_text_file(target);
  EXPECT_EQ(lines_of(written).size(), 21u);
  EXPECT_THAT(written, StartsWith("hz,mag_db,phase_deg,re,im\n"));
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);  // no temporary left behind
  // A failed command leaves an existing output untouched.
  const auto bad = run_cli({"model", "freqresp", kModel, "--from", "dlat", "--to", "nope", "--hz",
                            "1", "-o", target});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(testing::read_text_file(target), written);
  fs::remove_all(dir);
}

// A 300-state model (the R-50 with 143 structural modes on p and q): the
// poles, once, by the model's blocks, and the response by its reduced
// form, against the dense computations; a pipe gets no progress line.
TEST(ModelLarge, InfoAndFreqrespOfA300StateModelMatchTheDensePaths) {
  const StateSpace sys = testing::with_structural_modes(
      nominal().system, testing::structural_modes_for_states(300, 14));
  const std::string path = testing::write_temp_file(
      testing::model_file_text(sys, "r50-300", "a test"), ".yaml");
  const auto info = run_cli({"model", "info", path, "--json"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(info.err, "");
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["dims"]["states"], 300);
  const Eigen::VectorXcd dense = Eigen::EigenSolver<Eigen::MatrixXd>(sys.a(), false).eigenvalues();
  ASSERT_EQ(j["poles"].size(), 300u);
  for (Eigen::Index i = 0; i < dense.size(); ++i) {
    EXPECT_TRUE(has_pole_near(j["poles"], dense(i).real(), dense(i).imag(),
                              1e-9 * std::max(1.0, std::abs(dense(i)))))
        << dense(i);
  }
  EXPECT_EQ(j["unstable_poles"], 2);  // the rigid body's, as without the modes
  EXPECT_EQ(j["boundary_poles"], 1);

  const auto fr = run_cli({"model", "freqresp", path, "--from", "dlat", "--to", "p", "--hz", "0.5:60:300"});
  ASSERT_EQ(fr.exit_code, 0) << fr.err;
  EXPECT_EQ(fr.err, "");
  const auto rows = parse_freqresp_csv(fr.out);
  ASSERT_EQ(rows.size(), 300u);
  const int in = sys.input_index("dlat"), out = sys.output_index("p");
  for (const CsvRow& row : rows) {
    const std::complex<double> g = frequency_response_dense(sys, 2.0 * M_PI * row.hz)(out, in);
    EXPECT_LT(std::abs(std::complex<double>(row.re, row.im) - g), 1e-10 * std::abs(g)) << row.hz;
  }
  std::filesystem::remove(path);
}

TEST(ModelErrors, MissingFile) {
  const auto r = run_cli({"model", "info", "models/does-not-exist.yaml"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "aerotune: models/does-not-exist.yaml: cannot read the model file: No such file or directory\n");
}

TEST(ModelErrors, TypoedKeyNamesLineAndSuggestion) {
  std::string text = testing::read_text_file(std::string(AEROTUNE_SOURCE_DIR) + "/" + kModel);
  const auto at = text.find("\nsample_time:");
  ASSERT_NE(at, std::string::npos);
  text.replace(at + 1, 11, "sampel_time");
  const int line = static_cast<int>(std::count(text.begin(), text.begin() + at + 1, '\n')) + 1;
  const std::string path = testing::write_temp_file(text, ".yaml");
  for (const auto& args : {std::vector<std::string>{"model", "info", path},
                           std::vector<std::string>{"model", "freqresp", path, "--from", "dlat",
                                                    "--to", "p", "--hz", "1"}}) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err, "aerotune: " + path + ":" + std::to_string(line) +
                         ": unknown key 'sampel_time' (did you mean 'sample_time'?)\n");
  }
  std::remove(path.c_str());
}

TEST(ModelErrors, MalformedFile) {
  const std::string path = testing::write_temp_file("format: aerotune-model/1\nA: [[1, 2]\n", ".yaml");
  const auto r = run_cli({"model", "info", path, "--json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, StartsWith("aerotune: " + path + ":3: malformed YAML: "));
  std::remove(path.c_str());
}

TEST(ModelErrors, UnknownSignalNamesSuggestTheNearest) {
  auto r = run_cli({"model", "freqresp", kModel, "--from", "dlonn", "--to", "p", "--hz", "1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "aerotune: --from: model 'r50-hover' has no input 'dlonn' (did you mean 'dlon'?)\n");
  r = run_cli({"model", "freqresp", kModel, "--from", "dlat", "--to", "thetaa", "--hz", "1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "aerotune: --to: model 'r50-hover' has no output 'thetaa' (did you mean 'theta'?)\n");
  r = run_cli({"model", "freqresp", kModel, "--from", "p", "--to", "p", "--hz", "1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "aerotune: --from: 'p' is an output of model 'r50-hover', not an input; its inputs "
            "are: dlat, dlon, dped, dcol\n");
}

TEST(ModelErrors, BadFrequencyGrid) {
  const auto run_hz = [](const std::string& hz) {
    return run_cli({"model", "freqresp", kModel, "--from", "dlat", "--to", "p", "--hz", hz});
  };
  auto r = run_hz("abc");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "aerotune: --hz: 'abc' in 'abc' is not a number (expected F, F1,F2,... or F0:F1:N for "
            "N log-spaced points)\n");
  r = run_hz("0.1:10");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "aerotune: --hz: '0.1:10' is not a range; expected F0:F1:N (N log-spaced points from "
            "F0 to F1 Hz)\n");
  r = run_hz("1:10:2.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "aerotune: --hz: point count '2.5' in '1:10:2.5' must be an integer from 1 to 1000000\n");
}

TEST(ModelErrors, UsageErrorsExitTwo) {
  EXPECT_EQ(run_cli({"model"}).exit_code, 2);
  EXPECT_EQ(run_cli({"model", "freqresp", kModel, "--from", "dlat", "--hz", "1"}).exit_code, 2);
  EXPECT_EQ(run_cli({"model", "info", "--help"}).exit_code, 0);
}

}  // namespace
}  // namespace aerotune
