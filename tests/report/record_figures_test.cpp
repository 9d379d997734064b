// Figures from the engine's records: what each CSV is read into, and bad
// records rejected at their file and line.
#include "aerotune/report/record_figures.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <functional>

#include "aerotune/core/error.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

using Json = nlohmann::ordered_json;

// `content` in a new temporary file named ...`suffix`; its path.
std::string write_temp_file(const std::string& content, const std::string& suffix) {
  const char* dir = std::getenv("TMPDIR");
  std::string tmpl = std::string(dir && *dir ? dir : "/tmp") + "/aerotune-report-test-XXXXXX";
  const int fd = ::mkstemp(tmpl.data());
  ::close(fd);
  std::remove(tmpl.c_str());
  std::ofstream(tmpl + suffix, std::ios::binary) << content;
  return tmpl + suffix;
}

const Architecture& reference_architecture() {
  static const Architecture arch = build_architecture(testing::reference_spec());
  return arch;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const std::string kSweepHeader =
    "axis,phase,wn_hz,t90_ref_s,t90_s_nominal,t90_s_soft-rotor,t90_s_stiff-rotor,soft,hard,feasible,"
    "worst_goal,worst_model,worst_value,peak_actuator,peak_actuator_on,ok,stopped_by,evaluations,time_s\n";

TEST(SweepFigure, PerAxisThreePanelsWithTheStopAtTheHighestGoodWn) {
  const std::string csv = write_temp_file(
      kSweepHeader +
          "roll,step,1.4,0.5,0.6,0.62,0.58,0.3,0.98,true,disk-margins,stiff-rotor,0.98,0.9,dlat on nominal,true,,10,0.1\n"
          "roll,step,1.2,0.55,0.65,0.66,0.6,0.31,0.97,true,disk-margins,stiff-rotor,0.97,0.8,dlat on nominal,true,,10,0.1\n"
          "roll,step,1.6,0.45,inf,,0.5,0.29,1.2,false,\"disk-margins, roll\",stiff-rotor,1.2,1.1,dlat on nominal,false,actuator,10,0.1\n"
          "pitch,step,1.0,0.7,0.8,0.8,0.8,0.3,0.9,true,sensitivity,nominal,0.9,0.5,dlon on nominal,true,,10,0.1\n",
      ".csv");
  const Json f = sweep_figure(csv, reference_architecture(), 0);
  EXPECT_EQ(f["id"], "sweep-0");
  ASSERT_EQ(f["panels"].size(), 6u);  // roll then pitch, three panels each
  const Json& t90 = f["panels"][0];
  EXPECT_EQ(t90["title"], "roll: t90");
  // Sorted by wn; "inf" and "" are gaps (null), not made-up numbers.
  EXPECT_EQ(t90["series"][0]["x"], Json({1.2, 1.4, 1.6}));
  EXPECT_EQ(t90["series"][0]["y"], Json({0.65, 0.6, nullptr}));
  EXPECT_EQ(t90["series"][1]["y"], Json({0.66, 0.62, nullptr}));
  // The stop: the highest good wn (1.4), at the slowest model's t90.
  const Json& stop = t90["series"].back();
  EXPECT_EQ(stop["role"], "markers");
  EXPECT_EQ(stop["x"], Json({1.4}));
  EXPECT_EQ(stop["y"], Json({0.62}));
  // The failed step is crossed on the panel of what stopped it (the
  // actuator), with why; a quoted goal name keeps its comma.
  bool crossed = false;
  for (const Json& s : f["panels"][1]["series"]) {
    if (s["role"] == "worst") crossed = s["x"] == Json({1.6}) && s["y"] == Json({1.1}) && s["labels"][0] == "1.6 Hz: stopped by actuator";
  }
  const Json& goal = f["panels"][2];
  for (const Json& s : goal["series"]) {
    EXPECT_NE(s["role"], "worst");
    if (s["name"] == "worst hard goal") {
      EXPECT_EQ(s["labels"][2], "disk-margins, roll");
    }
  }
  EXPECT_TRUE(crossed);
}

TEST(SweepFigure, MissingColumnIsItsFileAndLine) {
  std::string header = kSweepHeader;
  header.replace(header.find(",peak_actuator,"), 14, "");
  const std::string csv = write_temp_file(header, ".csv");
  const std::string e = error_of([&] { sweep_figure(csv, reference_architecture(), 0); });
  EXPECT_NE(e.find(csv + ":1: header has no column 'peak_actuator'"), std::string::npos) << e;
}

TEST(SweepFigure, BadOkFieldIsItsLine) {
  const std::string csv = write_temp_file(
      kSweepHeader + "roll,step,1.4,0.5,0.6,0.62,0.58,0.3,0.98,true,g,m,0.98,0.9,x,yes,,10,0.1\n", ".csv");
  const std::string e = error_of([&] { sweep_figure(csv, reference_architecture(), 0); });
  EXPECT_NE(e.find(csv + ":2: column 'ok': 'yes' is not true or false"), std::string::npos) << e;
}

TEST(SimulationFigure, TheAxesTheRecordHas) {
  const std::string csv = write_temp_file(
      "t[s],roll.cmd[rad],roll.ref[rad],phi[rad],roll.u_cmd[1],dlat[1]\n0,0,0,0,0,0\n0.01,0.1,0.05,0.01,1.2,1\n", ".csv");
  const Json f = simulation_figure(csv, reference_architecture(), 2);
  EXPECT_EQ(f["id"], "simulation-2");
  ASSERT_EQ(f["panels"].size(), 2u);  // roll only: the others' signals are not in the record
  const Json& angle = f["panels"][0];
  ASSERT_EQ(angle["series"].size(), 3u);
  EXPECT_EQ(angle["series"][2]["name"], "phi");
  EXPECT_EQ(angle["series"][2]["y"], Json({0.0, 0.01}));
  EXPECT_EQ(angle["y"]["label"], "phi (rad)");
  const Json& act = f["panels"][1];
  ASSERT_EQ(act["series"].size(), 2u);
  EXPECT_EQ(act["series"][0]["name"], "roll.u_cmd (before saturation)");
  EXPECT_EQ(act["series"][0]["y"], Json({0.0, 1.2}));
  EXPECT_EQ(act["series"][1]["y"], Json({0.0, 1.0}));
}

TEST(SimulationFigure, ALongRecordKeepsEveryPeak) {
  // 5001 samples of a slow sine with one spike: drawn with at most 1200
  // points, the spike and both extremes of the sine among them.
  std::string text = "t,phi\n";
  for (int k = 0; k <= 5000; ++k) {
    const double y = k == 3217 ? 7.5 : std::sin(k * 0.001);
    text += fmt::format("{},{}\n", k * 0.001, y);
  }
  const Json f = simulation_figure(write_temp_file(text, ".csv"), reference_architecture(), 0);
  const Json& phi = f["panels"][0]["series"][0];
  ASSERT_LE(phi["y"].size(), 1200u);
  double top = -1, bottom = 1;
  bool spike = false;
  for (std::size_t i = 0; i < phi["y"].size(); ++i) {
    const double y = phi["y"][i].get<double>();
    spike = spike || (y == 7.5 && phi["x"][i].get<double>() == 3.217);
    if (y < 7) top = std::max(top, y);
    bottom = std::min(bottom, y);
  }
  EXPECT_TRUE(spike);
  EXPECT_NEAR(top, 1.0, 1e-6);            // sin peaks at t = pi/2 s
  EXPECT_NEAR(bottom, -1.0, 1e-6);        // and is smallest at t = 3 pi/2 s
}

TEST(SimulationFigure, ARecordWithoutTheSpecsSignalsIsRejected) {
  const std::string csv = write_temp_file("t,x\n0,1\n", ".csv");
  const std::string e = error_of([&] { simulation_figure(csv, reference_architecture(), 0); });
  EXPECT_NE(e.find(csv + ":1: header has no controlled variable of the spec's axes (phi, theta, psi, hdot)"),
            std::string::npos)
      << e;
}

TEST(FsfFigure, BandEstimateAndDesigned) {
  const std::string csv =
      write_temp_file("t,step,lower,upper,designed\n0,0,-0.1,0.1,0\n0.01,0.5,0.4,0.6,0.45\n", ".csv");
  const Json f = fsf_figure(csv, 0);
  const Json& s = f["panels"][0]["series"];
  ASSERT_EQ(s.size(), 3u);
  // The band: upper forward, lower back.
  EXPECT_EQ(s[0]["x"], Json({0.0, 0.01, 0.01, 0.0}));
  EXPECT_EQ(s[0]["y"], Json({0.1, 0.6, 0.4, -0.1}));
  EXPECT_EQ(s[2]["y"], Json({0.0, 0.45}));
  const std::string bad = write_temp_file("t,step,lower\n0,0,0\n", ".csv");
  EXPECT_NE(error_of([&] { fsf_figure(bad, 0); }).find(bad + ":1: header has no column 'upper'"), std::string::npos);
}

}  // namespace
}  // namespace aerotune
