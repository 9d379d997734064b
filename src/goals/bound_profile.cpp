#include "aerotune/goals/bound_profile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {
std::string prefix(const std::string& context) {
  return context.empty() ? std::string("bound profile: ") : context + ": ";
}
}  // namespace

BoundProfile::BoundProfile() : BoundProfile({BoundPoint{1.0, 0.0}}) {}

BoundProfile::BoundProfile(std::vector<BoundPoint> points, const std::string& context)
    : points_(std::move(points)) {
  if (points_.empty()) throw InputError(prefix(context) + "needs at least one (Hz, dB) point");
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const BoundPoint& p = points_[i];
    if (!(p.frequency_hz > 0.0) || !std::isfinite(p.frequency_hz)) {
      throw InputError(fmt::format("{}point {}: frequency must be a finite value > 0 Hz (got {})",
                                   prefix(context), i + 1, p.frequency_hz));
    }
    if (!std::isfinite(p.gain_db)) {
      throw InputError(
          fmt::format("{}point {}: gain must be finite dB (got {})", prefix(context), i + 1, p.gain_db));
    }
    if (i > 0 && p.frequency_hz < points_[i - 1].frequency_hz) {
      throw InputError(fmt::format(
          "{}point {}: frequencies must not decrease ({} Hz follows {} Hz)", prefix(context), i + 1,
          p.frequency_hz, points_[i - 1].frequency_hz));
    }
    if (i > 1 && p.frequency_hz == points_[i - 2].frequency_hz) {
      throw InputError(fmt::format("{}point {}: at most two points (a step) at {} Hz",
                                   prefix(context), i + 1, p.frequency_hz));
    }
  }
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (i > 0 && points_[i].frequency_hz == points_[i - 1].frequency_hz) {
      right_db_.back() = points_[i].gain_db;  // the step's upper side
      continue;
    }
    breakpoints_.push_back(points_[i].frequency_hz);
    left_db_.push_back(points_[i].gain_db);
    right_db_.push_back(points_[i].gain_db);
  }
}

BoundProfile BoundProfile::flat(double gain_db, const std::string& context) {
  return BoundProfile({BoundPoint{1.0, gain_db}}, context);
}

BoundProfile BoundProfile::low_frequency_step(double peak_db, double low_db,
                                              double low_frequency_hz,
                                              const std::string& context) {
  return BoundProfile({BoundPoint{low_frequency_hz, std::min(low_db, peak_db)},
                       BoundPoint{low_frequency_hz, peak_db}},
                      context);
}

int BoundProfile::segment_of(double f) const {
  // First breakpoint >= f: f lies in the segment ending there.
  return static_cast<int>(std::lower_bound(breakpoints_.begin(), breakpoints_.end(), f) -
                          breakpoints_.begin());
}

double BoundProfile::segment_gain_db(int s, double f) const {
  const int nb = static_cast<int>(breakpoints_.size());
  if (s <= 0) return left_db_.front();
  if (s >= nb) return right_db_.back();
  const double f0 = breakpoints_[s - 1], f1 = breakpoints_[s];
  const double t = std::log(f / f0) / std::log(f1 / f0);
  return right_db_[s - 1] + t * (left_db_[s] - right_db_[s - 1]);
}

double BoundProfile::gain_db(double f) const {
  const int s = segment_of(f);
  if (s < static_cast<int>(breakpoints_.size()) && breakpoints_[s] == f) {
    return std::min(left_db_[s], right_db_[s]);
  }
  return segment_gain_db(s, f);
}

double BoundProfile::gain_at_rad_s(double w) const {
  return std::pow(10.0, gain_db(w / kTwoPi) / 20.0);
}

}  // namespace aerotune
