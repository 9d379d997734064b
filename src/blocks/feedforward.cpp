#include "aerotune/blocks/feedforward.hpp"

#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
enum { kA, kB, kC };
Eigen::MatrixXd scalar(double v) { return Eigen::MatrixXd::Constant(1, 1, v); }
}  // namespace

std::vector<Parameter> FeedforwardBlock::default_parameters() {
  return {
      {"a", 0.0, true, -1e300, 1e300, "", "zero of FF(z) = c (z - a)/(z - b)"},
      {"b", 0.0, true, -0.999, 0.999, "", "pole of FF(z) (|b| < 1 keeps FF stable)"},
      {"c", 0.0, true, -1e300, 1e300, "", "gain of FF(z) (its value at z -> infinity)"},
  };
}

FeedforwardBlock::FeedforwardBlock(std::string name, double sample_time,
                                   std::vector<Parameter> parameters)
    : Block(std::move(name), sample_time, {{"in", ""}}, {{"out", ""}},
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(),
                                              kType)) {
  rebuild();
}

StateSpace FeedforwardBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  const double a = value(kA), b = value(kB), c = value(kC);
  // c (z - a)/(z - b) = c + c (b - a)/(z - b)
  derivatives[kA].dc = scalar(-c);
  derivatives[kB].da = scalar(1.0);
  derivatives[kB].dc = scalar(c);
  derivatives[kC].dc = scalar(b - a);
  derivatives[kC].dd = scalar(1.0);
  return StateSpace(scalar(b), scalar(1.0), scalar(c * (b - a)), scalar(c), sample_time(),
                    {{"x", ""}}, inputs(), outputs());
}

}  // namespace aerotune
