#include "aerotune/blocks/lead_lag.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/constants.hpp"
#include "blocks/continuous_filter.hpp"
#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
enum { kK, kFz, kFp };
}  // namespace

std::vector<Parameter> LeadLagBlock::default_parameters() {
  return {
      {"k", 1.0, false, -1e300, 1e300, "", "DC gain of k (s/wz + 1)/(s/wp + 1)"},
      {"fz", 1.0, false, -1e300, 1e300, "Hz", "zero frequency, wz = 2 pi fz"},
      {"fp", 10.0, false, -1e300, 1e300, "Hz", "pole frequency, wp = 2 pi fp"},
  };
}

const std::vector<BlockOptionInfo>& LeadLagBlock::option_info() {
  static const std::vector<BlockOptionInfo> o = {
      {"discretization", "tustin", {"tustin", "zoh"},
       "Tustin pre-warped at sqrt(wz wp), or zero-order hold"}};
  return o;
}

LeadLagBlock::LeadLagBlock(std::string name, double sample_time, std::vector<Parameter> parameters,
                           const BlockOptions& options)
    : Block(std::move(name), sample_time, {{"in", ""}}, {{"out", ""}},
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(), kType)) {
  options.check(option_info());
  zoh_ = blocks_detail::filter_discretization(options, "tustin") ==
         blocks_detail::FilterDiscretization::kZeroOrderHold;
  rebuild();
}

OptionValues LeadLagBlock::option_values() const {
  if (zoh_) return {{"discretization", "zoh"}};
  return {};
}

// k (s/wz + 1)/(s/wp + 1) = k (wp/wz) [1 + (wz - wp)/(s + wp)]:
//   A = -wp, B = 1, C = k (wp/wz)(wz - wp), D = k wp/wz.
StateSpace LeadLagBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  const double ts = sample_time(), nyquist = 0.5 / ts;
  const double k = value(kK), fz = value(kFz), fp = value(kFp);
  require(fz > 0.0 && fz < nyquist,
          fmt::format("fz = {} Hz violates 0 < fz < Nyquist = {} Hz", fz, nyquist));
  require(fp > 0.0 && fp < nyquist,
          fmt::format("fp = {} Hz violates 0 < fp < Nyquist = {} Hz", fp, nyquist));
  const double wz = kTwoPi * fz, wp = kTwoPi * fp;
  blocks_detail::ContinuousDesign c;
  c.a = Eigen::MatrixXd::Constant(1, 1, -wp);
  c.b = Eigen::MatrixXd::Ones(1, 1);
  c.c = Eigen::MatrixXd::Constant(1, 1, k * wp / wz * (wz - wp));
  c.d = Eigen::MatrixXd::Constant(1, 1, k * wp / wz);
  c.derivatives.resize(3);
  const auto m = [](double v) { return Eigen::MatrixXd::Constant(1, 1, v); };
  // C = k (wp - wp^2/wz), D = k wp/wz.
  c.derivatives[kK].dc = m(wp / wz * (wz - wp));
  c.derivatives[kK].dd = m(wp / wz);
  c.derivatives[kFz].dc = m(kTwoPi * k * wp * wp / (wz * wz));
  c.derivatives[kFz].dd = m(-kTwoPi * k * wp / (wz * wz));
  c.derivatives[kFp].da = m(-kTwoPi);
  c.derivatives[kFp].dc = m(kTwoPi * k * (1.0 - 2.0 * wp / wz));
  c.derivatives[kFp].dd = m(kTwoPi * k / wz);
  // Pre-warp at w0 = sqrt(wz wp), below Nyquist as both are:
  // dw0/dfz = pi wp/w0, dw0/dfp = pi wz/w0.
  const double w0 = std::sqrt(wz * wp);
  c.prewarp_rad_s = w0;
  c.dprewarp = {0.0, kPi * wp / w0, kPi * wz / w0};
  return blocks_detail::discretize_design(
      c, zoh_ ? blocks_detail::FilterDiscretization::kZeroOrderHold
              : blocks_detail::FilterDiscretization::kTustin,
      ts, {{"x", ""}}, inputs(), outputs(), derivatives);
}

}  // namespace aerotune
