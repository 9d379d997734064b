#include "aerotune/blocks/lag.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/lti/discretize.hpp"
#include "blocks/parameter_list.hpp"

namespace aerotune {

std::vector<Parameter> LagBlock::default_parameters() {
  return {{"tau", 0.1, false, -1e300, 1e300, "s", "time constant of 1/(tau s + 1)"}};
}

LagBlock::LagBlock(std::string name, double sample_time, std::vector<Parameter> parameters)
    : Block(std::move(name), sample_time, {{"in", ""}}, {{"out", ""}},
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(),
                                              kType)) {
  rebuild();
}

StateSpace LagBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  const double tau = value(0), ts = sample_time();
  require(tau > 0.0, fmt::format("tau = {} s violates tau > 0", tau));
  // Ad = exp(-Ts/tau), Bd = 1 - Ad: dAd/dtau = Ad Ts/tau^2 = -dBd/dtau.
  const double ad = std::exp(-ts / tau);
  const double dad = ad * ts / (tau * tau);
  derivatives[0].da = Eigen::MatrixXd::Constant(1, 1, dad);
  derivatives[0].db = Eigen::MatrixXd::Constant(1, 1, -dad);
  const StateSpace cont(Eigen::MatrixXd::Constant(1, 1, -1.0 / tau),
                        Eigen::MatrixXd::Constant(1, 1, 1.0 / tau), Eigen::MatrixXd::Ones(1, 1),
                        Eigen::MatrixXd::Zero(1, 1), 0.0, {{"x", ""}}, inputs(), outputs());
  return discretize(cont, ts);
}

}  // namespace aerotune
