// The identification flight (part 1's test setup), shared by the
// JIO test and the fit chain: the nominal R-50 hover model flown under
// this project's tuned controller (specs/r50-inner-loop.yaml with
// tests/fixtures/tune/r50.gains.yaml) in the hybrid simulation (CVODE
// between samples), a log sweep injected at each actuator in turn (one
// record per axis), white noise on the measured outputs and a
// turbulence-like gust disturbance; the responses by the joint
// input-output method.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/ident/excitation.hpp"
#include "aerotune/ident/frequency_response_estimate.hpp"
#include "aerotune/ident/noise.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/sim/actuator_excitation.hpp"
#include "aerotune/sim/hybrid_simulation.hpp"
#include "ident/frf_test_systems.hpp"
#include "support/reference_problem.hpp"

namespace aerotune::testing {


inline const std::vector<std::string> kActuators = {"dlat", "dlon", "dped", "dcol"};
inline const std::vector<std::string> kExcitations = {"dlat_sid", "dlon_sid", "dped_sid", "dcol_sid"};
// The measured outputs: the rates and the climb rate (the on-axis
// responses), the attitudes (the source's phi/dlat, theta/dlon).
inline const std::vector<std::string> kOutputs = {"p", "q", "r", "hdot", "phi", "theta"};
inline const std::vector<std::string> kGusts = {"ug", "vg", "wg"};

// The model with gust inputs: the body velocities relative to the air are
// u - ug, v - vg, w - wg, so a gust enters through the velocity columns of A.
inline StateSpace with_gust_inputs(const StateSpace& m) {
  const int n = m.num_states();
  Eigen::MatrixXd b(n, m.num_inputs() + 3);
  b.leftCols(m.num_inputs()) = m.b();
  Channels inputs = m.inputs();
  for (int g = 0; g < 3; ++g) {
    int state = -1;
    for (int s = 0; s < n; ++s)
      if (m.states()[static_cast<std::size_t>(s)].name == std::string(1, "uvw"[g])) state = s;
    b.col(m.num_inputs() + g) = -m.a().col(state);
    inputs.push_back({kGusts[static_cast<std::size_t>(g)], "ft/s"});
  }
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(m.num_outputs(), m.num_inputs() + 3);
  d.leftCols(m.num_inputs()) = m.d();
  return StateSpace(m.a(), b, m.c(), d, 0.0, m.states(), inputs, m.outputs());
}

// The tuned reference loop around the gust-driven nominal model, with an
// excitation input at each actuator.
inline Architecture identification_loop() {
  const TuningSpec& spec = reference_spec();
  Architecture tuned = build_architecture(spec);
  const std::string gains = source_path("tests/fixtures/tune/r50.gains.yaml");
  apply_gains(load_gains_file(gains), gains, tuned);
  Diagram d = tuned.diagram();
  for (const std::string& g : kGusts) {
    d.plant_inputs.push_back(g);
    d.inputs.push_back(g);
  }
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(plant_block(with_gust_inputs(spec.models[0].model.system),
                                        tuned.sample_time()));
  Architecture with_gusts(std::move(d), std::move(plants), {tuned.model_name(0)});
  with_gusts.set_parameter_values(tuned.parameter_values());
  std::vector<std::pair<std::string, std::string>> injections;
  for (std::size_t i = 0; i < kActuators.size(); ++i)
    injections.emplace_back(kActuators[i], kExcitations[i]);
  return with_actuator_excitations(with_gusts, injections);
}

inline int column(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  return static_cast<int>(it - names.begin());
}

// The flight test's responses (every actuator to every output), computed once.
inline const FrfResult& r50_flight_test() {
  static const FrfResult result = [] {
    const Architecture loop = identification_loop();
    const std::vector<std::string>& inputs = loop.diagram().inputs;
    ExcitationOptions sweep;
    sweep.kind = ExcitationKind::kSweep;
    sweep.from_hz = 0.3;
    sweep.to_hz = 8.0;
    sweep.duration_s = 50.0;
    sweep.start_s = 2.0;
    sweep.end_s = 2.0;
    // Small enough to stay in the linear range, large enough to stand out
    // of the turbulence (normalised stick).
    const std::vector<double> amplitude = {0.04, 0.04, 0.1, 0.1};
    FrfData data;
    data.sample_time = loop.sample_time();
    data.inputs = kActuators;
    data.outputs = kOutputs;
    data.instruments = kExcitations;
    HybridSimulationOptions sim;
    sim.points_per_sample = 1;
    sim.rtol = 1e-7;
    sim.atol = 1e-9;
    for (std::size_t axis = 0; axis < kActuators.size(); ++axis) {
      ExcitationOptions o = sweep;
      o.amplitude = {amplitude[axis]};
      const Eigen::VectorXd sid = make_excitation({kExcitations[axis]}, o).signals.col(0);
      Eigen::MatrixXd exogenous = Eigen::MatrixXd::Zero(sid.size(), static_cast<Eigen::Index>(inputs.size()));
      exogenous.col(column(inputs, kExcitations[axis])) = sid;
      // Gusts: first-order (Dryden-like) noise, 1 ft/s, correlation time 1 s.
      for (std::size_t g = 0; g < kGusts.size(); ++g) {
        Ar1Disturbance gust(1.0, std::exp(-loop.sample_time() / 1.0), 300 + 10 * axis + g);
        for (Eigen::Index k = 0; k < sid.size(); ++k)
          exogenous(k, column(inputs, kGusts[g])) = gust.next();
      }
      const HybridSimulationResult run = simulate_hybrid(loop, 0, exogenous, sim);
      const auto nu = static_cast<Eigen::Index>(kActuators.size());
      const auto ny = static_cast<Eigen::Index>(kOutputs.size());
      Eigen::MatrixXd record(sid.size(), nu + ny + nu);
      for (Eigen::Index i = 0; i < nu; ++i) {
        record.col(i) = run.actuators.col(column(run.actuator_names, kActuators[static_cast<std::size_t>(i)]));
        EXPECT_LT(record.col(i).cwiseAbs().maxCoeff(), 1.0)
            << "actuator " << kActuators[static_cast<std::size_t>(i)] << " saturates";
        record.col(nu + ny + i) = exogenous.col(column(inputs, kExcitations[static_cast<std::size_t>(i)]));
      }
      for (Eigen::Index o = 0; o < ny; ++o) {
        // Sensor noise: 0.005 rad/s on the rates, 0.05 ft/s on the climb
        // rate, 0.002 rad on the attitudes.
        const std::string& name = kOutputs[static_cast<std::size_t>(o)];
        const double noise = name == "hdot" ? 0.05 : (name == "phi" || name == "theta" ? 0.002 : 0.005);
        record.col(nu + o) = run.outputs.col(column(run.output_names, name)) +
                             white_noise(sid.size(), noise, 500 + 10 * axis + static_cast<std::uint64_t>(o));
      }
      data.records.push_back(record);
    }
    FrfOptions fo;
    fo.from_hz = 0.4;
    fo.to_hz = 7.0;
    fo.points = 50;
    return estimate_frequency_responses(data, fo);
  }();
  return result;
}

}  // namespace aerotune::testing
