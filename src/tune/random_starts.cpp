#include "tune/random_starts.hpp"

#include <algorithm>
#include <cmath>

namespace aerotune::tune_detail {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

std::mt19937_64 start_generator(std::uint64_t seed, std::uint64_t k) {
  return std::mt19937_64(splitmix64(splitmix64(seed) ^ k));
}

double uniform01(std::mt19937_64& generator) {
  return static_cast<double>(generator() >> 11) * 0x1.0p-53;
}

Eigen::VectorXd start_point(const VariableScaling& scaling, const Eigen::VectorXd& y0,
                            std::uint64_t seed, int k, double half_width, double spread) {
  if (k == 0) return y0;
  std::mt19937_64 generator = start_generator(seed, static_cast<std::uint64_t>(k));
  Eigen::VectorXd y(scaling.size());
  for (int i = 0; i < scaling.size(); ++i) {
    const ParameterScale& s = scaling.scale(i);
    const double lo = std::isfinite(s.y_lower) ? y0[i] - spread * (y0[i] - s.y_lower)
                                               : y0[i] - half_width;
    const double hi = std::isfinite(s.y_upper) ? y0[i] + spread * (s.y_upper - y0[i])
                                               : y0[i] + half_width;
    const double u = uniform01(generator);  // drawn for every parameter: stream layout fixed
    y[i] = std::clamp(lo + (hi - lo) * u, s.y_lower, s.y_upper);
  }
  return y;
}

}  // namespace aerotune::tune_detail
