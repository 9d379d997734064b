#include "aerotune/lti/frequency_grid.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"

namespace aerotune {

std::vector<double> frequency_grid_rad_s(const FrequencyGridOptions& o, double ts,
                                         const std::string& context) {
  const double nyquist_hz = 0.5 / ts;
  const auto fail = [&context](const std::string& what) { throw InputError(context + ": " + what); };
  if (!(o.from_hz > 0.0) || !std::isfinite(o.from_hz)) {
    fail(fmt::format("grid.from_hz must be a finite frequency > 0 Hz (got {})", o.from_hz));
  }
  if (!(o.nyquist_fraction > 0.0 && o.nyquist_fraction < 1.0)) {
    fail(fmt::format("grid.nyquist_fraction must be in (0, 1) (got {})", o.nyquist_fraction));
  }
  if (o.points < 2) fail(fmt::format("grid.points must be >= 2 (got {})", o.points));
  double to_hz = o.to_hz;
  if (to_hz == 0.0) {
    to_hz = o.nyquist_fraction * nyquist_hz;
  } else if (!(to_hz < nyquist_hz) || !std::isfinite(to_hz)) {
    fail(fmt::format("grid.to_hz must be below Nyquist, {} Hz (got {}); 0 means just below it",
                     nyquist_hz, to_hz));
  }
  if (!(to_hz > o.from_hz)) {
    fail(fmt::format("the grid must end above grid.from_hz = {} Hz (it ends at {} Hz)", o.from_hz,
                     to_hz));
  }
  return logspace(kTwoPi * o.from_hz, kTwoPi * to_hz, o.points);
}

}  // namespace aerotune
