#include "aerotune/blocks/gain.hpp"

#include "blocks/parameter_list.hpp"

namespace aerotune {

std::vector<Parameter> GainBlock::default_parameters() {
  return {{"k", 1.0, false, -1e300, 1e300, "", "gain: out = k in"}};
}

GainBlock::GainBlock(std::string name, double sample_time, std::vector<Parameter> parameters)
    : Block(std::move(name), sample_time, {{"in", ""}}, {{"out", ""}},
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(),
                                              kType)) {
  rebuild();
}

StateSpace GainBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  derivatives[0].dd = Eigen::MatrixXd::Ones(1, 1);
  return StateSpace::gain(Eigen::MatrixXd::Constant(1, 1, value(0)), sample_time(), inputs(),
                          outputs());
}

}  // namespace aerotune
