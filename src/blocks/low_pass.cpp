#include "aerotune/blocks/low_pass.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/constants.hpp"
#include "blocks/continuous_filter.hpp"
#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
enum { kFc, kZeta };
}  // namespace

std::vector<Parameter> LowPassBlock::default_parameters(int order) {
  std::vector<Parameter> p = {
      {"fc", 20.0, false, -1e300, 1e300, "Hz", "cut-off (natural) frequency, wc = 2 pi fc"}};
  if (order == 2) p.push_back({"zeta", 0.7071, false, -1e300, 1e300, "", "damping ratio"});
  return p;
}

const std::vector<BlockOptionInfo>& LowPassBlock::option_info() {
  static const std::vector<BlockOptionInfo> o = {
      {"order", "2", {"1", "2"}, "1: wc/(s + wc); 2: wc^2/(s^2 + 2 zeta wc s + wc^2)"},
      {"discretization", "tustin", {"tustin", "zoh"}, "Tustin pre-warped at wc, or zero-order hold"}};
  return o;
}

int LowPassBlock::order_of(const BlockOptions& options) {
  return options.choice("order", {"1", "2"}, "2") == "1" ? 1 : 2;
}

LowPassBlock::LowPassBlock(std::string name, double sample_time, std::vector<Parameter> parameters,
                           const BlockOptions& options)
    : Block(std::move(name), sample_time, {{"in", ""}}, {{"out", ""}},
            blocks_detail::checked_parameters(std::move(parameters),
                                              default_parameters(order_of(options)), kType)) {
  options.check(option_info());
  order_ = order_of(options);
  zoh_ = blocks_detail::filter_discretization(options, "tustin") ==
         blocks_detail::FilterDiscretization::kZeroOrderHold;
  rebuild();
}

OptionValues LowPassBlock::option_values() const {
  OptionValues v;
  if (order_ != 2) v.emplace_back("order", "1");
  if (zoh_) v.emplace_back("discretization", "zoh");
  return v;
}

StateSpace LowPassBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  const double ts = sample_time(), nyquist = 0.5 / ts;
  const double fc = value(kFc);
  require(fc > 0.0 && fc < nyquist,
          fmt::format("fc = {} Hz violates 0 < fc < Nyquist = {} Hz", fc, nyquist));
  const double w = kTwoPi * fc;
  blocks_detail::ContinuousDesign c;
  c.derivatives.resize(order_);
  c.prewarp_rad_s = w;
  c.dprewarp.assign(order_, 0.0);
  c.dprewarp[kFc] = kTwoPi;
  Channels states;
  if (order_ == 1) {
    // x' = -wc x + wc in, out = x.
    c.a = Eigen::MatrixXd::Constant(1, 1, -w);
    c.b = Eigen::MatrixXd::Constant(1, 1, w);
    c.c = Eigen::MatrixXd::Ones(1, 1);
    c.d = Eigen::MatrixXd::Zero(1, 1);
    c.derivatives[kFc].da = Eigen::MatrixXd::Constant(1, 1, -kTwoPi);
    c.derivatives[kFc].db = Eigen::MatrixXd::Constant(1, 1, kTwoPi);
    states = {{"x", ""}};
  } else {
    const double zeta = value(kZeta);
    require(zeta > 0.0, fmt::format("zeta = {} violates zeta > 0", zeta));
    // x1' = x2, x2' = wc^2 (in - x1) - 2 zeta wc x2, out = x1.
    c.a.resize(2, 2);
    c.a << 0.0, 1.0, -w * w, -2.0 * zeta * w;
    c.b.resize(2, 1);
    c.b << 0.0, w * w;
    c.c.resize(1, 2);
    c.c << 1.0, 0.0;
    c.d = Eigen::MatrixXd::Zero(1, 1);
    RealizationDerivative& dw = c.derivatives[kFc];
    dw.da = Eigen::MatrixXd::Zero(2, 2);
    dw.da(1, 0) = -2.0 * w * kTwoPi;
    dw.da(1, 1) = -2.0 * zeta * kTwoPi;
    dw.db = Eigen::MatrixXd::Zero(2, 1);
    dw.db(1, 0) = 2.0 * w * kTwoPi;
    RealizationDerivative& dz = c.derivatives[kZeta];
    dz.da = Eigen::MatrixXd::Zero(2, 2);
    dz.da(1, 1) = -2.0 * w;
    states = {{"x", ""}, {"x_rate", ""}};
  }
  return blocks_detail::discretize_design(
      c, zoh_ ? blocks_detail::FilterDiscretization::kZeroOrderHold
              : blocks_detail::FilterDiscretization::kTustin,
      ts, states, inputs(), outputs(), derivatives);
}

}  // namespace aerotune
