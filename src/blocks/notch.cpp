#include "aerotune/core/constants.hpp"
#include "aerotune/blocks/notch.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"

#include "aerotune/lti/discretize.hpp"
#include "blocks/continuous_filter.hpp"
#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
enum { kWz, kZz, kWp, kZp };
}  // namespace

std::vector<Parameter> NotchBlock::default_parameters(bool centre_form) {
  if (centre_form) {
    return {
        {"fc", 20.0, false, -1e300, 1e300, "Hz", "centre frequency, w0 = 2 pi fc"},
        {"width", 10.0, false, -1e300, 1e300, "Hz", "bandwidth of the pole pair, 2 zp w0 / 2 pi"},
        {"depth", -20.0, false, -1e300, 1e300, "dB", "gain at the centre frequency (< 0)"},
    };
  }
  return {
      {"wz", 11.880, false, -1e300, 1e300, "rad/s", "frequency of the complex zero pair"},
      {"zz", 0.2241, false, -1e300, 1e300, "", "damping of the zero pair"},
      {"wp", 30.0, false, -1e300, 1e300, "rad/s", "frequency of the pole pair"},
      {"zp", 1.0, false, -1e300, 1e300, "",
       "damping of the pole pair (1 = double real pole at -wp)"},
  };
}

const std::vector<BlockOptionInfo>& NotchBlock::option_info() {
  static const std::vector<BlockOptionInfo> o = {
      {"form", "poles_zeros", {"poles_zeros", "centre_width_depth"},
       "parameters wz, zz, wp, zp, or fc, width, depth"}};
  return o;
}

bool NotchBlock::centre_form_of(const BlockOptions& options) {
  return options.choice("form", {"poles_zeros", "centre_width_depth"}, "poles_zeros") ==
         "centre_width_depth";
}

NotchBlock::NotchBlock(std::string name, double sample_time, std::vector<Parameter> parameters,
                       const BlockOptions& options)
    : Block(std::move(name), sample_time, {{"in", ""}}, {{"out", ""}},
            blocks_detail::checked_parameters(std::move(parameters),
                                              default_parameters(centre_form_of(options)), kType)) {
  options.check(option_info());
  centre_ = centre_form_of(options);
  rebuild();
}

OptionValues NotchBlock::option_values() const {
  if (centre_) return {{"form", "centre_width_depth"}};
  return {};
}

// N(s) = 1 + 2 (zz - zp) w0 s/(s^2 + 2 zp w0 s + w0^2) with 2 zp w0 = 2 pi
// width and 2 zz w0 = 2 pi width r, r = 10^(depth/20):
//   A = [0 1; -w0^2 -2 pi width], B = [0; 1], C = [0, 2 pi width (r - 1)], D = 1.
StateSpace NotchBlock::build_centre(std::vector<RealizationDerivative>& derivatives) const {
  enum { kFc, kWidth, kDepth };
  const double ts = sample_time(), nyquist = 0.5 / ts;
  const double fc = value(kFc), width = value(kWidth), depth = value(kDepth);
  require(fc > 0.0 && fc < nyquist,
          fmt::format("fc = {} Hz violates 0 < fc < Nyquist = {} Hz", fc, nyquist));
  require(width > 0.0, fmt::format("width = {} Hz violates width > 0", width));
  require(depth < 0.0, fmt::format("depth = {} dB violates depth < 0 (a notch attenuates)", depth));
  const double w0 = kTwoPi * fc, r = std::pow(10.0, depth / 20.0);
  blocks_detail::ContinuousDesign c;
  c.a.resize(2, 2);
  c.a << 0.0, 1.0, -w0 * w0, -kTwoPi * width;
  c.b.resize(2, 1);
  c.b << 0.0, 1.0;
  c.c.resize(1, 2);
  c.c << 0.0, kTwoPi * width * (r - 1.0);
  c.d = Eigen::MatrixXd::Ones(1, 1);
  c.derivatives.resize(3);
  c.derivatives[kFc].da = Eigen::MatrixXd::Zero(2, 2);
  c.derivatives[kFc].da(1, 0) = -2.0 * w0 * kTwoPi;
  c.derivatives[kWidth].da = Eigen::MatrixXd::Zero(2, 2);
  c.derivatives[kWidth].da(1, 1) = -kTwoPi;
  c.derivatives[kWidth].dc = Eigen::MatrixXd::Zero(1, 2);
  c.derivatives[kWidth].dc(0, 1) = kTwoPi * (r - 1.0);
  c.derivatives[kDepth].dc = Eigen::MatrixXd::Zero(1, 2);
  c.derivatives[kDepth].dc(0, 1) = kTwoPi * width * r * std::log(10.0) / 20.0;
  c.prewarp_rad_s = w0;
  c.dprewarp = {kTwoPi, 0.0, 0.0};
  return blocks_detail::discretize_design(c, blocks_detail::FilterDiscretization::kTustin, ts,
                                          {{"n1", ""}, {"n2", ""}}, inputs(), outputs(),
                                          derivatives);
}

// Controllable canonical form of
//   N(s) = K (s^2 + 2 zz wz s + wz^2)/(s^2 + 2 zp wp s + wp^2),  K = wp^2/wz^2
//        = K + K ((2 zz wz - 2 zp wp) s + (wz^2 - wp^2))/(s^2 + 2 zp wp s + wp^2).
StateSpace NotchBlock::continuous() const {
  if (centre_) {
    throw Error(ErrorKind::kInternal, "NotchBlock::continuous() is the poles_zeros form's design");
  }
  const double wz = value(kWz), zz = value(kZz), wp = value(kWp), zp = value(kZp);
  const double k = wp * wp / (wz * wz);
  Eigen::MatrixXd a(2, 2), b(2, 1), c(1, 2), d(1, 1);
  a << 0.0, 1.0, -wp * wp, -2.0 * zp * wp;
  b << 0.0, 1.0;
  c << k * (wz * wz - wp * wp), k * (2.0 * zz * wz - 2.0 * zp * wp);
  d << k;
  return StateSpace(a, b, c, d, 0.0, {{"n1", ""}, {"n2", ""}}, inputs(), outputs());
}

StateSpace NotchBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  if (centre_) return build_centre(derivatives);
  const double ts = sample_time();
  const double wz = value(kWz), zz = value(kZz), wp = value(kWp), zp = value(kZp);
  require(wz > 0.0 && wz * ts < kPi,
          fmt::format("wz = {} rad/s violates 0 < wz < pi/Ts = {} rad/s (the pre-warp frequency "
                      "must be below Nyquist)",
                      wz, kPi / ts));
  require(zz >= 0.0, fmt::format("zz = {} violates zz >= 0", zz));
  require(wp > 0.0, fmt::format("wp = {} rad/s violates wp > 0", wp));
  require(zp > 0.0, fmt::format("zp = {} violates zp > 0 (the poles must be stable)", zp));
  const StateSpace cont = continuous();

  const double k = wp * wp / (wz * wz);
  const double dk_dwz = -2.0 * wp * wp / (wz * wz * wz);
  const double dk_dwp = 2.0 * wp / (wz * wz);
  const double c1 = wz * wz - wp * wp;                // C = k [c1, c2]
  const double c2 = 2.0 * zz * wz - 2.0 * zp * wp;
  std::vector<RealizationDerivative> dcont(4);
  auto row = [](double x, double y) {
    Eigen::MatrixXd m(1, 2);
    m << x, y;
    return m;
  };
  dcont[kWz].dc = row(dk_dwz * c1 + k * 2.0 * wz, dk_dwz * c2 + k * 2.0 * zz);
  dcont[kWz].dd = Eigen::MatrixXd::Constant(1, 1, dk_dwz);
  dcont[kZz].dc = row(0.0, k * 2.0 * wz);
  dcont[kWp].da = Eigen::MatrixXd::Zero(2, 2);
  dcont[kWp].da(1, 0) = -2.0 * wp;
  dcont[kWp].da(1, 1) = -2.0 * zp;
  dcont[kWp].dc = row(dk_dwp * c1 - k * 2.0 * wp, dk_dwp * c2 - k * 2.0 * zp);
  dcont[kWp].dd = Eigen::MatrixXd::Constant(1, 1, dk_dwp);
  dcont[kZp].da = Eigen::MatrixXd::Zero(2, 2);
  dcont[kZp].da(1, 1) = -2.0 * wp;
  dcont[kZp].dc = row(0.0, -k * 2.0 * wp);

  // The Tustin constant depends on wz through the pre-warp.
  double dtustin_dwz = 0.0;
  const double tustin_k = blocks_detail::tustin_constant(wz, ts, &dtustin_dwz);
  std::vector<double> dtustin(4, 0.0);
  dtustin[kWz] = dtustin_dwz;
  auto disc = blocks_detail::tustin_with_derivatives(cont.a(), cont.b(), cont.c(), cont.d(),
                                                     tustin_k, dtustin, dcont);
  derivatives = std::move(disc.derivatives);

  DiscretizationOptions options;
  options.method = DiscretizationMethod::kTustin;
  options.prewarp_rad_s = wz;
  return discretize(cont, ts, options);
}

}  // namespace aerotune
