#include "aerotune/blocks/saturation.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "blocks/parameter_list.hpp"

namespace aerotune {

std::vector<Parameter> SaturationBlock::default_parameters() {
  return {
      {"lower", -1.0, false, -1e300, 1e300, "", "lower limit of the signal"},
      {"upper", 1.0, false, -1e300, 1e300, "", "upper limit of the signal"},
  };
}

Channels SaturationBlock::default_outputs() { return {{"out", ""}, {"excess", ""}}; }

SaturationBlock::SaturationBlock(std::string name, double sample_time,
                                 std::vector<Parameter> parameters)
    : Block(std::move(name), sample_time, {{"in", ""}}, default_outputs(),
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(),
                                              kType)) {
  rebuild();
}

double SaturationBlock::saturate(double in) const { return std::clamp(in, lower(), upper()); }

bool SaturationBlock::has_feedthrough(int /*input*/, int /*output*/) const { return true; }

StateSpace SaturationBlock::build(std::vector<RealizationDerivative>& /*derivatives*/) const {
  require(lower() < upper(),
          fmt::format("lower = {} and upper = {} violate lower < upper", lower(), upper()));
  Eigen::MatrixXd d(2, 1);
  d << 1.0, 0.0;  // linear analysis: out = in, excess = 0
  return StateSpace::gain(d, sample_time(), inputs(), outputs());
}

}  // namespace aerotune
