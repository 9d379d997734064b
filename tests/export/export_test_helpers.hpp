// Shared pieces of the export tests: the reference architecture with
// non-trivial gains, a recorded closed-loop manoeuvre, temp dirs and shell.
#pragma once

#include <sys/wait.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/export/c_export.hpp"
#include "aerotune/sim/discrete_controller.hpp"
#include "support/reference_problem.hpp"

namespace aerotune::testing {

// A design that flies the hover model (closed loop stable; checked in
// generated_code_test), every tunable off its default, feedforward on, and a
// narrower roll actuator range.
inline Architecture tuned_reference_architecture() { return reference_with_feedforward_gains(); }

// One run of the engine's controller: what went in and what came out.
struct Recording {
  Eigen::MatrixXd commands;      // steps x exogenous inputs
  Eigen::MatrixXd measurements;  // steps x plant outputs read
  Eigen::MatrixXd actuators;     // steps x plant inputs
  Eigen::MatrixXd signals;       // steps x every signal
  Eigen::VectorXd final_state;
  int reset_at = -1;  // the controller is reset before this step
};

// Closed loop with the discrete plant of model 0 (as tests/sim's run_loop),
// the controller reset once mid-run. Measurements carry a small 21 Hz
// (1/rev) ripple that the plant does not see.
inline Recording record_manoeuvre(const Architecture& arch, const Eigen::MatrixXd& commands,
                                  int reset_at) {
  DiscreteController ctrl(arch);
  const StateSpace& p = arch.plant(0).realization();
  const auto& in_ch = arch.plant_input_channels(0);
  const auto& out_ch = arch.plant_output_channels(0);
  const Eigen::Index steps = commands.rows();
  Recording r;
  r.commands = commands;
  r.reset_at = reset_at;
  r.measurements.resize(steps, static_cast<Eigen::Index>(out_ch.size()));
  r.actuators.resize(steps, static_cast<Eigen::Index>(in_ch.size()));
  r.signals.resize(steps, arch.num_signals());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.num_states());
  Eigen::VectorXd u_full = Eigen::VectorXd::Zero(p.num_inputs());
  Eigen::VectorXd meas(out_ch.size()), act(in_ch.size());
  ctrl.reset();
  for (Eigen::Index k = 0; k < steps; ++k) {
    if (k == reset_at) ctrl.reset();
    const Eigen::VectorXd y = p.c() * x;
    const double t = static_cast<double>(k) * arch.sample_time();
    for (std::size_t j = 0; j < out_ch.size(); ++j) {
      meas(j) = y(out_ch[j]) + 1e-3 * std::sin(2.0 * 3.141592653589793 * 21.0 * t + 0.7 * j);
    }
    ctrl.step(commands.row(k).transpose(), meas, act);
    for (std::size_t i = 0; i < in_ch.size(); ++i) u_full(in_ch[i]) = act(i);
    r.measurements.row(k) = meas.transpose();
    r.actuators.row(k) = act.transpose();
    r.signals.row(k) = ctrl.signals().transpose();
    x = p.a() * x + p.b() * u_full;
  }
  r.final_state = ctrl.state();
  return r;
}

// Doublets and steps on every axis, turn-coordination rates, and a large
// roll and climb command that saturate dlat and dcol.
inline Eigen::MatrixXd manoeuvre_commands(const Architecture& arch, int steps) {
  const auto& inputs = arch.diagram().inputs;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(steps, static_cast<Eigen::Index>(inputs.size()));
  const auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      if (inputs[i] == name) return static_cast<Eigen::Index>(i);
    }
    throw std::runtime_error("no input " + name);
  };
  const double deg = 3.141592653589793 / 180.0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * arch.sample_time();
    c(k, column("roll.cmd")) = (t >= 0.2 && t < 1.2) ? 15 * deg : (t >= 1.2 && t < 2.2) ? -15 * deg
                             : (t >= 3.0) ? 60 * deg : 0.0;
    c(k, column("pitch.cmd")) = t >= 3.5 ? 20 * deg : (t >= 0.5 ? 5 * deg : 0.0);
    c(k, column("yaw.cmd")) = t >= 1.0 ? 10 * deg : 0.0;
    c(k, column("heave.cmd")) = t >= 4.0 ? 40.0 : (t >= 1.5 ? 1.0 : 0.0);
    c(k, column("roll.w_tc")) = 0.02 * std::sin(1.3 * t);
    c(k, column("pitch.w_tc")) = 0.01 * std::cos(0.7 * t);
    c(k, column("yaw.w_tc")) = 0.05 * std::sin(0.9 * t);
  }
  return c;
}

// A fresh temporary directory, removed by the destructor.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/aerotune-export-XXXXXX";
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs a /bin/sh command; its exit status (-1 when it did not exit).
inline int run_shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
}

inline bool have_program(const std::string& name) {
  return run_shell("command -v " + name + " >/dev/null 2>&1") == 0;
}

// The driver's input file for a recording.
inline std::string driver_input(const Recording& r, int num_signals, int num_states) {
  std::ostringstream os;
  os.precision(17);
  os << r.commands.cols() << " " << r.measurements.cols() << " " << r.actuators.cols() << " "
     << num_signals << " " << num_states << " " << r.commands.rows() << " " << r.reset_at << "\n";
  for (Eigen::Index k = 0; k < r.commands.rows(); ++k) {
    for (Eigen::Index i = 0; i < r.commands.cols(); ++i) os << r.commands(k, i) << " ";
    for (Eigen::Index i = 0; i < r.measurements.cols(); ++i) os << r.measurements(k, i) << " ";
    os << "\n";
  }
  return os.str();
}

// The driver's output: per step actuators then signals, then the state.
struct DriverOutput {
  Eigen::MatrixXd actuators, signals;
  Eigen::VectorXd final_state;
};

inline DriverOutput parse_driver_output(const std::string& text, Eigen::Index steps,
                                        Eigen::Index actuators, Eigen::Index signals,
                                        Eigen::Index states) {
  std::istringstream in(text);
  DriverOutput out;
  out.actuators.resize(steps, actuators);
  out.signals.resize(steps, signals);
  out.final_state.resize(states);
  for (Eigen::Index k = 0; k < steps; ++k) {
    for (Eigen::Index i = 0; i < actuators; ++i) in >> out.actuators(k, i);
    for (Eigen::Index i = 0; i < signals; ++i) in >> out.signals(k, i);
  }
  for (Eigen::Index i = 0; i < states; ++i) in >> out.final_state(i);
  if (!in) throw std::runtime_error("driver output is short or malformed");
  return out;
}

}  // namespace aerotune::testing
