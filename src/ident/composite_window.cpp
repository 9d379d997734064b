#include "aerotune/ident/composite_window.hpp"

#include <cmath>
#include <limits>

namespace aerotune {

WindowEstimate composite_estimate(const std::vector<WindowEstimate>& estimates) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const auto usable = [](const WindowEstimate& e) {
    return std::isfinite(e.h.real()) && std::isfinite(e.h.imag()) && std::isfinite(e.coherence) &&
           std::isfinite(e.random_error) && e.random_error >= 0.0;
  };
  for (const WindowEstimate& e : estimates)
    if (usable(e) && e.random_error == 0.0) return e;
  std::complex<double> h = 0.0;
  double coherence = 0.0, error = 0.0, total = 0.0;
  for (const WindowEstimate& e : estimates) {
    if (!usable(e)) continue;
    const double w = 1.0 / (e.random_error * e.random_error);
    h += w * e.h;
    coherence += w * e.coherence;
    error += w * e.random_error;
    total += w;
  }
  if (!(total > 0.0)) return {{kNaN, kNaN}, kNaN, kNaN};
  return {h / total, coherence / total, error / total};
}

}  // namespace aerotune
