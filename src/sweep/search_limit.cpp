// The sweep's stopping rule: step outward until the first bad wn (inward
// when the start is already bad), then bisect the bracket. Kept apart from the tuning so it can be checked on a
// predicate whose limit is known.
#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"
#include "aerotune/sweep/sweep.hpp"

namespace aerotune {

double search_limit(double start, double step, double to, double lowest, double tolerance,
                    const std::function<bool(double wn, const std::string& phase)>& try_wn,
                    double* first_bad) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(step > 0.0) || !(tolerance > 0.0) || !(lowest > 0.0) || !(start >= lowest) ||
      !(to >= start)) {
    throw InputError(
        "sweep: search needs step > 0, tolerance > 0 and 0 < lowest <= start <= to");
  }
  double good = nan, bad = nan;
  // k counts steps so the tried values do not accumulate rounding.
  for (long k = 0;; ++k) {
    const double wn = start + static_cast<double>(k) * step;
    if (wn > to * (1.0 + 1e-12)) break;
    if (try_wn(wn, "step")) {
      good = wn;
    } else {
      bad = wn;
      break;
    }
  }
  if (std::isnan(good) && !std::isnan(bad)) {
    // Already past the limit at the start: step inward to the first good wn.
    for (long k = 1;; ++k) {
      const double wn = start - static_cast<double>(k) * step;
      if (wn < lowest * (1.0 - 1e-12)) break;
      if (try_wn(wn, "inward")) {
        good = wn;
        break;
      }
      bad = wn;
    }
  }
  if (first_bad != nullptr) *first_bad = bad;
  if (std::isnan(good) || std::isnan(bad)) return good;
  while (bad - good > tolerance) {
    const double mid = 0.5 * (good + bad);
    if (try_wn(mid, "bisect")) {
      good = mid;
    } else {
      bad = mid;
    }
  }
  if (first_bad != nullptr) *first_bad = bad;
  return good;
}

}  // namespace aerotune
