// Building small diagrams by hand in tests: parameter settings, block
// instances, a first-order plant.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/diagram.hpp"
#include "aerotune/blocks/plant.hpp"
#include "aerotune/blocks/factory.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune::testing {

// A parameter set to `v`, tunable or not.
inline ParameterOverride parameter(const std::string& name, double v, bool tunable = true) {
  ParameterOverride o;
  o.name = name;
  o.value = v;
  o.tunable = tunable;
  return o;
}
inline ParameterOverride fixed(const std::string& name, double v) {
  return parameter(name, v, false);
}
inline ParameterOverride tunable(const std::string& name, double v, double lower, double upper) {
  ParameterOverride o = parameter(name, v, true);
  o.lower = lower;
  o.upper = upper;
  return o;
}

// A block of `type` at sample time ts with its options, its ports bound to signals.
inline BlockInstance block_instance(const std::string& type, const std::string& name,
                                    std::vector<std::string> ins, std::vector<std::string> outs,
                                    std::vector<ParameterOverride> params = {},
                                    std::vector<double> signs = {}, double ts = 0.01,
                                    std::vector<BlockOption> options = {}) {
  BlockSpec spec;
  spec.type = type;
  spec.name = name;
  spec.sample_time = ts;
  spec.options = std::move(options);
  spec.parameters = std::move(params);
  spec.signs = std::move(signs);
  return {make_block(spec), std::move(ins), std::move(outs), ""};
}

// G(s) = a / (s + a): input u, output y, state x.
inline StateSpace first_order(double a) {
  return StateSpace(Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Constant(1, 1, a),
                    Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Zero(1, 1), 0.0,
                    {{"x", ""}}, {{"u", ""}}, {{"y", ""}});
}

// r -> (+) -> k -> u -> plant -> y, e = r - y, an analysis point at u.
inline Diagram unity_feedback(double k, double ts) {
  Diagram d;
  d.sample_time = ts;
  d.inputs = {"r"};
  d.plant_inputs = {"u"};
  d.plant_outputs = {"y"};
  d.analysis_points = {"u"};
  d.blocks.push_back(block_instance("sum", "err", {"r", "y"}, {"e"}, {}, {1, -1}, ts));
  d.blocks.push_back(block_instance("gain", "k", {"e"}, {"u"}, {parameter("k", k)}, {}, ts));
  return d;
}

// A standard plant P (inputs w1..w<nw>, u1..u<nu>; outputs z1..z<nz>,
// y1..y<ny>, in that order; discrete at ts or continuous) under static
// output feedback u = K y by a matrix_gain "K" of tunable entries starting
// at k0 in [k_lower, k_upper]. The exogenous inputs are the w, the
// analysis points the u.
inline Architecture static_output_feedback(const StateSpace& plant, int nw, int nu, int nz, int ny,
                                           double ts, double k0 = 0.0, double k_lower = -1e300,
                                           double k_upper = 1e300) {
  const auto names = [](const std::string& base, int n) {
    std::vector<std::string> v;
    for (int i = 1; i <= n; ++i) v.push_back(base + std::to_string(i));
    return v;
  };
  const auto w = names("w", nw), u = names("u", nu), z = names("z", nz), y = names("y", ny);
  Channels in, out;
  for (const auto& n : w) in.push_back({n, ""});
  for (const auto& n : u) in.push_back({n, ""});
  for (const auto& n : z) out.push_back({n, ""});
  for (const auto& n : y) out.push_back({n, ""});
  Channels states;
  for (int i = 1; i <= plant.num_states(); ++i) states.push_back({"x" + std::to_string(i), ""});
  const StateSpace named(plant.a(), plant.b(), plant.c(), plant.d(), plant.sample_time(), states, in, out);
  Diagram d;
  d.sample_time = ts;
  d.inputs = w;
  d.plant_inputs = w;
  d.plant_inputs.insert(d.plant_inputs.end(), u.begin(), u.end());
  d.plant_outputs = z;
  d.plant_outputs.insert(d.plant_outputs.end(), y.begin(), y.end());
  d.analysis_points = u;
  BlockSpec spec;
  spec.type = "matrix_gain";
  spec.name = "K";
  spec.sample_time = ts;
  spec.options = {{"outputs", std::to_string(nu), ""}, {"inputs", std::to_string(ny), ""}};
  for (int i = 1; i <= nu; ++i) {
    for (int j = 1; j <= ny; ++j) spec.parameters.push_back(
          tunable("K" + std::to_string(i) + "_" + std::to_string(j), k0, k_lower, k_upper));
  }
  d.blocks.push_back({make_block(spec), y, u, ""});
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(std::make_unique<PlantBlock>("plant", ts, named));
  return Architecture(std::move(d), std::move(plants), {"plant"});
}

}  // namespace aerotune::testing
