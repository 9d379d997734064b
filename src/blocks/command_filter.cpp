#include "aerotune/core/constants.hpp"
#include "aerotune/blocks/command_filter.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/lti/discretize.hpp"
#include "blocks/discretization_derivatives.hpp"
#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
enum { kWn, kZeta };
}  // namespace

std::vector<Parameter> CommandFilterBlock::default_parameters() {
  return {
      {"wn", 1.0, false, -1e300, 1e300, "Hz",
       "natural frequency of w^2/(s^2 + 2 zeta w s + w^2), w = 2 pi wn"},
      {"zeta", 1.0, false, -1e300, 1e300, "", "damping ratio (1 = critically damped)"},
  };
}

Channels CommandFilterBlock::default_inputs() { return {{"cmd", ""}}; }
Channels CommandFilterBlock::default_outputs() { return {{"ref", ""}, {"rate", ""}}; }

CommandFilterBlock::CommandFilterBlock(std::string name, double sample_time,
                                       std::vector<Parameter> parameters)
    : Block(std::move(name), sample_time, default_inputs(), default_outputs(),
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(),
                                              kType)) {
  rebuild();
}

StateSpace CommandFilterBlock::continuous() const {
  const double w = kTwoPi * value(kWn), zeta = value(kZeta);
  Eigen::MatrixXd a(2, 2), b(2, 1);
  a << 0.0, 1.0, -w * w, -2.0 * zeta * w;
  b << 0.0, w * w;
  return StateSpace(a, b, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 1), 0.0,
                    {{"ref", ""}, {"rate", ""}}, inputs(), outputs());
}

StateSpace CommandFilterBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  require(value(kWn) > 0.0, fmt::format("wn = {} Hz violates wn > 0", value(kWn)));
  require(value(kZeta) >= 0.0, fmt::format("zeta = {} violates zeta >= 0", value(kZeta)));
  const StateSpace cont = continuous();
  const double w = kTwoPi * value(kWn), zeta = value(kZeta);

  std::vector<RealizationDerivative> dcont(2);
  // d/dwn = 2 pi d/dw
  dcont[kWn].da = Eigen::MatrixXd::Zero(2, 2);
  dcont[kWn].da(1, 0) = -2.0 * w * kTwoPi;
  dcont[kWn].da(1, 1) = -2.0 * zeta * kTwoPi;
  dcont[kWn].db = Eigen::MatrixXd::Zero(2, 1);
  dcont[kWn].db(1, 0) = 2.0 * w * kTwoPi;
  dcont[kZeta].da = Eigen::MatrixXd::Zero(2, 2);
  dcont[kZeta].da(1, 1) = -2.0 * w;

  auto zoh = blocks_detail::zoh_with_derivatives(cont.a(), cont.b(), cont.c(), cont.d(),
                                                 sample_time(), dcont);
  derivatives = std::move(zoh.derivatives);
  return discretize(cont, sample_time());
}

}  // namespace aerotune
