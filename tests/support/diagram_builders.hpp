// Building small diagrams by hand in tests: parameter settings, block
// instances, a first-order plant.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/diagram.hpp"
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

// A block of `type` at sample time ts, its ports bound to signals.
inline BlockInstance block_instance(const std::string& type, const std::string& name,
                                    std::vector<std::string> ins, std::vector<std::string> outs,
                                    std::vector<ParameterOverride> params = {},
                                    std::vector<double> signs = {}, double ts = 0.01) {
  BlockSpec spec;
  spec.type = type;
  spec.name = name;
  spec.sample_time = ts;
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

}  // namespace aerotune::testing
