#include "aerotune/core/constants.hpp"
#include "aerotune/ident/noise.hpp"

#include <cmath>

namespace aerotune {

double GaussianNoise::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  // 53-bit uniforms; u1 in (0, 1] keeps the logarithm finite.
  const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * kScale;
  const double u2 = static_cast<double>(engine_() >> 11) * kScale;
  const double radius = std::sqrt(-2.0 * std::log(u1));
  spare_ = radius * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return radius * std::cos(2.0 * kPi * u2);
}

Ar1Disturbance::Ar1Disturbance(double std, double pole, std::uint64_t seed)
    : noise_(seed), std_(std), pole_(pole) {}

double Ar1Disturbance::next() {
  if (!started_) {
    started_ = true;
    state_ = std_ * noise_.next();
  } else {
    state_ = pole_ * state_ + std_ * std::sqrt(1.0 - pole_ * pole_) * noise_.next();
  }
  return state_;
}

}  // namespace aerotune
