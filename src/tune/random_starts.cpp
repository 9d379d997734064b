#include "tune/random_starts.hpp"

#include <algorithm>
#include <cmath>

namespace aerotune::tune_detail {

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
