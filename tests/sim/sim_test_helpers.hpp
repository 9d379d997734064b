// Small closed loops shared by the simulation tests.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/blocks/factory.hpp"
#include "support/diagram_builders.hpp"
#include "support/reference_problem.hpp"

namespace aerotune::testing {

// x' = -x + u, y = x; e = r - y; PI (kP 0.5, kI 2, kaw) into a +-1
// saturation. One loop "y": command r, controlled y, actuator u.
inline Architecture first_order_pi(double kaw) {
  const double ts = 0.01;
  const auto value = [](const char* name, double v) {  // the block's default tunability
    ParameterOverride p;
    p.name = name;
    p.value = v;
    return p;
  };
  Diagram d;
  d.sample_time = ts;
  d.inputs = {"r"};
  d.blocks.push_back(block_instance("sum", "err", {"r", "y"}, {"e"}, {}, {1, -1}, ts));
  d.blocks.push_back(block_instance("pi", "pi", {"e", "aw"}, {"uc"},
                                    {value("kP", 0.5), value("kI", 2.0), value("kaw", kaw)}, {}, ts));
  d.blocks.push_back(block_instance("saturation", "sat", {"uc"}, {"u", "aw"},
                                    {value("lower", -1.0), value("upper", 1.0)}, {}, ts));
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

inline Architecture tuned_reference_architecture() { return reference_with_moderate_gains(); }

}  // namespace aerotune::testing
