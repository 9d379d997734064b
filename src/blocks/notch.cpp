#include "aerotune/core/constants.hpp"
#include "aerotune/blocks/notch.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/lti/discretize.hpp"
#include "blocks/discretization_derivatives.hpp"
#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
enum { kWz, kZz, kWp, kZp };
}  // namespace

std::vector<Parameter> NotchBlock::default_parameters() {
  return {
      {"wz", 11.880, false, -1e300, 1e300, "rad/s", "frequency of the complex zero pair"},
      {"zz", 0.2241, false, -1e300, 1e300, "", "damping of the zero pair"},
      {"wp", 30.0, false, -1e300, 1e300, "rad/s", "frequency of the pole pair"},
      {"zp", 1.0, false, -1e300, 1e300, "",
       "damping of the pole pair (1 = double real pole at -wp)"},
  };
}

NotchBlock::NotchBlock(std::string name, double sample_time, std::vector<Parameter> parameters)
    : Block(std::move(name), sample_time, {{"in", ""}}, {{"out", ""}},
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(),
                                              kType)) {
  rebuild();
}

// Controllable canonical form of
//   N(s) = K (s^2 + 2 zz wz s + wz^2)/(s^2 + 2 zp wp s + wp^2),  K = wp^2/wz^2
//        = K + K ((2 zz wz - 2 zp wp) s + (wz^2 - wp^2))/(s^2 + 2 zp wp s + wp^2).
StateSpace NotchBlock::continuous() const {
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
