#include "aerotune/core/constants.hpp"
#include "aerotune/ident/describing_function.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"

namespace aerotune {

namespace {
}  // namespace

std::complex<double> relay_describing_function(double amplitude, double hysteresis, double a) {
  if (!(a > 0.0) || a < hysteresis) {
    throw InputError(fmt::format(
        "relay describing function: input amplitude a = {} must be > 0 and >= eps = {}", a,
        hysteresis));
  }
  const double r = hysteresis / a;
  return (4.0 * amplitude / (kPi * a)) * std::complex<double>(std::sqrt(1.0 - r * r), -r);
}

RelayPrediction predict_relay_oscillation(const StateSpace& loop, int input, int output,
                                          RelayPath path, const RelayOptions& options) {
  options.validate();
  if (input < 0 || input >= loop.num_inputs() || output < 0 || output >= loop.num_outputs()) {
    throw InputError(fmt::format("relay prediction: channel {} -> {} outside the loop's {} "
                                 "inputs and {} outputs", input, output, loop.num_inputs(),
                                 loop.num_outputs()));
  }
  const StateSpace siso = loop.select_indices({input}, {output});
  const FrequencyResponseEvaluator eval(siso);
  const bool discrete = siso.is_discrete();
  const double ts = siso.sample_time();
  const double d = options.amplitude;
  const double eps =
      path == RelayPath::kRelay ? options.hysteresis : options.integrator_hysteresis;
  const double line = -kPi * eps / (4.0 * d);  // Im of -1/N(a) for every a

  Eigen::MatrixXcd g(1, 1);
  auto plant = [&](double w) {
    eval.at_rad_s(w, g);
    return g(0, 0);
  };
  auto loop_at = [&](double w) {
    std::complex<double> l = plant(w);
    if (discrete) {
      const std::complex<double> zinv = std::polar(1.0, -w * ts);
      l *= std::pow(zinv, options.decision_delay_samples);
      if (path == RelayPath::kIntegratorRelay) l *= ts / (1.0 - zinv);
    } else if (path == RelayPath::kIntegratorRelay) {
      l /= std::complex<double>(0.0, w);
    }
    return l;
  };
  auto f = [&](double w) { return loop_at(w).imag() - line; };

  // Log grid up to just below Nyquist (discrete) or over a wide band.
  const double w_hi = discrete ? (kPi / ts) * (1.0 - 1e-9) : 1e4;
  const double w_lo = discrete ? (kPi / ts) * 1e-6 : 1e-4;
  constexpr int kGrid = 4000;
  RelayPrediction out;
  double w_prev = w_lo;
  double f_prev = f(w_prev);
  for (int i = 1; i < kGrid; ++i) {
    const double w = w_lo * std::pow(w_hi / w_lo, static_cast<double>(i) / (kGrid - 1));
    const double fw = f(w);
    if ((f_prev < 0.0) != (fw < 0.0)) {
      double a = w_prev, b = w, fa = f_prev;
      for (int it = 0; it < 200 && (b - a) > 1e-15 * b; ++it) {
        const double mid = 0.5 * (a + b);
        const double fm = f(mid);
        if ((fm < 0.0) == (fa < 0.0)) {
          a = mid;
          fa = fm;
        } else {
          b = mid;
        }
      }
      const double root = 0.5 * (a + b);
      const std::complex<double> l = loop_at(root);
      if (l.real() < 0.0) {
        out.exists = true;
        out.frequency_rad_s = root;
        out.relay_input_amplitude = 4.0 * d * std::abs(l) / kPi;
        out.output_amplitude = 4.0 * d * std::abs(plant(root)) / kPi;
        return out;
      }
    }
    w_prev = w;
    f_prev = fw;
  }
  out.note = fmt::format(
      "no limit cycle predicted: the {} loop's Nyquist curve does not cross Im = {:.6g} in the "
      "left half plane below {:.6g} rad/s",
      to_string(path), line, w_hi);
  return out;
}

}  // namespace aerotune
