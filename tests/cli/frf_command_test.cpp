// aerotune excite and aerotune frf run as a user would: a sweep written by
// excite, a record made from it, the responses and the index; bad records
// (missing column, time not increasing, NaN, too short) exit 2 naming the
// file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/run_cli.hpp"
#include "ident/frf_test_systems.hpp"

namespace aerotune::testing {
namespace {

// A record t,u,y of the test resonance driven by `u` (100 Hz).
std::string record_csv(const std::vector<double>& u, double noise) {
  const SecondOrder p = resonance(2.0, 0.3, 2.0, 0.01);
  Eigen::VectorXd uv = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  const Eigen::VectorXd y = p.filter(uv) + white_noise(uv.size(), noise, 9);
  std::string out = "t[s],u[1],y[rad/s]\n";
  for (Eigen::Index k = 0; k < uv.size(); ++k)
    out += std::to_string(k * 0.01) + "," + std::to_string(uv(k)) + "," + std::to_string(y(k)) + "\n";
  return out;
}

TEST(FrfCommand, ExciteThenFrfWritesOneFilePerPairAndAnIndex) {
  const std::string sweep = temp_path(".csv");
  const CliResult e = run_cli({"excite", "sweep", "--from-hz", "0.2", "--to-hz", "8", "--duration",
                               "40", "--amplitude", "0.1", "--name", "u", "-o", sweep, "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const nlohmann::json summary = nlohmann::json::parse(e.out);
  for (const char* key : {"band", "amplitude", "duration_s", "crest_factor", "excited_band"})
    EXPECT_TRUE(summary.contains(key)) << key;
  const std::vector<std::string> lines = lines_of(read_text_file(sweep));
  ASSERT_EQ(lines[0], "t[s],u[1]");
  std::vector<double> u;
  for (std::size_t i = 1; i < lines.size(); ++i) u.push_back(std::stod(lines[i].substr(lines[i].find(',') + 1)));
  const std::string rec = write_temp_file(record_csv(u, 0.01), ".csv");
  const std::string dir = temp_path("-frf");
  const CliResult f = run_cli({"frf", rec, "--inputs", "u", "--outputs", "y", "--from-hz", "0.3",
                               "--to-hz", "6", "--points", "30", "-o", dir, "--json"});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const nlohmann::json index = nlohmann::json::parse(f.out);
  ASSERT_EQ(index["pairs"].size(), 1u);
  const nlohmann::json& pair = index["pairs"][0];
  EXPECT_EQ(pair["method"], "siso");
  EXPECT_EQ(pair["unit"], "rad/s per 1");
  EXPECT_GT(pair["coherent"]["points"].get<int>(), 20);
  const std::vector<std::string> frf = lines_of(read_text_file(dir + "/" + pair["file"].get<std::string>()));
  ASSERT_EQ(frf.size(), 31u);
  EXPECT_EQ(frf[0], "hz,mag_db,phase_deg,coherence,re,im,random_error");
  // The row at 2 Hz-ish: the magnitude in dB is that of re + j im.
  double hz, mag, phase, coh, re, im, err;
  ASSERT_EQ(std::sscanf(frf[15].c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &hz, &mag, &phase, &coh, &re, &im, &err), 7);
  EXPECT_NEAR(mag, 20.0 * std::log10(std::hypot(re, im)), 1e-9);
  EXPECT_NEAR(std::abs(std::complex<double>(re, im) - resonance(2.0, 0.3, 2.0, 0.01).response(hz)) /
                  std::abs(resonance(2.0, 0.3, 2.0, 0.01).response(hz)),
              0.0, 0.05);
  std::filesystem::remove_all(dir);
  std::remove(rec.c_str());
  std::remove(sweep.c_str());
}

void expect_bad_record(const std::string& content, const std::string& where,
                       const std::string& what, const std::string& from_hz = "0.5") {
  const std::string rec = write_temp_file(content, ".csv");
  const CliResult r = run_cli({"frf", rec, "--inputs", "u", "--outputs", "y", "--from-hz", from_hz,
                               "--to-hz", "5", "-o", temp_path("-frf")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(rec + ":" + where), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  std::remove(rec.c_str());
}

std::string good_rows(int rows) {
  std::string s;
  for (int k = 0; k < rows; ++k) s += std::to_string(k * 0.01) + "," + std::to_string(std::sin(k * 0.1)) + ",0.5\n";
  return s;
}

TEST(FrfCommand, BadRecordsExitTwoWithFileAndLine) {
  expect_bad_record("t,u,z\n" + good_rows(10), "1", "no column 'y'");
  expect_bad_record("t,u,y\n0,1,2\n0.01,1,2\n0.005,1,2\n", "4", "does not increase");
  expect_bad_record("t,u,y\n0,1,2\n0.01,nan,2\n", "3", "not a finite number");
  // 10 s of data; 0.3 Hz needs two windows of two periods, 13.3 s.
  expect_bad_record("t,u,y\n" + good_rows(1000), "1001", "needs at least 13.3", "0.3");
  expect_bad_record("t,u,y\n0,1,2\n0.01,1,2\n0.03,1,2\n", "4", "uniform sampling");
}

TEST(FrfCommand, ExciteRejectsASignalOutsideTheRange) {
  const CliResult r = run_cli({"excite", "doublet", "--dt", "0.5", "--amplitude", "0.2", "--range",
                               "-0.1,0.1", "-o", temp_path(".csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("never clipped"), std::string::npos) << r.err;
  const CliResult k = run_cli({"excite", "swep", "--amplitude", "0.1"});
  EXPECT_EQ(k.exit_code, 2);
  EXPECT_NE(k.err.find("sweep"), std::string::npos) << k.err;
}

}  // namespace
}  // namespace aerotune::testing
