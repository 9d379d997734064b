// Small closed loops shared by the simulation tests.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/blocks/factory.hpp"
#include "architecture/test_helpers.hpp"

namespace aerotune::testing {

// x' = -x + u, y = x; e = r - y; PI (kP 0.5, kI 2, kaw) into a +-1
// saturation. One loop "y": command r, controlled y, actuator u.
inline Architecture first_order_pi(double kaw) {
  const double ts = 0.01;
  const auto block = [&](const std::string& type, const std::string& name,
                         std::vector<ParameterOverride> params = {},
                         std::vector<double> signs = {}) {
    BlockSpec spec;
    spec.type = type;
    spec.name = name;
    spec.sample_time = ts;
    spec.parameters = std::move(params);
    spec.signs = std::move(signs);
    return make_block(spec);
  };
  const auto value = [](const char* name, double v) {
    ParameterOverride p;
    p.name = name;
    p.value = v;
    return p;
  };
  Diagram d;
  d.sample_time = ts;
  d.inputs = {"r"};
  d.blocks.push_back({block("sum", "err", {}, {1, -1}), {"r", "y"}, {"e"}, ""});
  d.blocks.push_back({block("pi", "pi", {value("kP", 0.5), value("kI", 2.0), value("kaw", kaw)}),
                      {"e", "aw"},
                      {"uc"},
                      ""});
  d.blocks.push_back({block("saturation", "sat", {value("lower", -1.0), value("upper", 1.0)}),
                      {"uc"},
                      {"u", "aw"},
                      ""});
  d.plant_inputs = {"u"};
  d.plant_outputs = {"y"};
  AxisSpec loop;
  loop.name = "y";
  loop.command = "r";
  loop.controlled = "y";
  loop.actuator = "u";
  d.axes.push_back(loop);
  const StateSpace model(Eigen::MatrixXd::Constant(1, 1, -1.0),
                         Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 1, 1.0),
                         Eigen::MatrixXd::Zero(1, 1), 0.0, {}, {{"u", ""}}, {{"y", ""}});
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(plant_block(model, ts));
  return Architecture(std::move(d), std::move(plants), {"lag"});
}

// The reference architecture with moderate gains on every axis (stable on
// the nominal model, well inside the actuator range for small commands).
inline Architecture tuned_reference_architecture() {
  Architecture arch = reference_architecture();
  const std::vector<std::pair<const char*, double>> gains = {
      {"roll.kP", 0.35}, {"roll.kI", 0.2},  {"roll.kD", 0.06},  {"roll.c", 0.02},
      {"pitch.kP", 0.5}, {"pitch.kI", 0.3}, {"pitch.kD", 0.1},  {"yaw.kP", 0.6},
      {"yaw.kI", 0.2},   {"yaw.kD", 0.1},   {"heave.kP", 0.05}, {"heave.kI", 0.02}};
  for (const auto& [name, v] : gains) arch.set_parameter(arch.parameter_index(name), v);
  return arch;
}

}  // namespace aerotune::testing
