#include "aerotune/lti/model_parameter.hpp"

#include <algorithm>

#include "aerotune/core/random.hpp"

namespace aerotune {

std::vector<int> uncertain_parameter_indices(const std::vector<ModelParameter>& parameters) {
  std::vector<int> out;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    if (parameters[i].uncertain()) out.push_back(static_cast<int>(i));
  }
  return out;
}

Eigen::VectorXd parameter_values(const std::vector<ModelParameter>& parameters) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(parameters.size()));
  for (std::size_t i = 0; i < parameters.size(); ++i) v[static_cast<Eigen::Index>(i)] = parameters[i].value;
  return v;
}

Eigen::VectorXd sample_parameter_values(const std::vector<ModelParameter>& parameters,
                                        std::uint64_t seed, std::uint64_t index) {
  std::mt19937_64 generator = stream_generator(seed, index);
  Eigen::VectorXd v = parameter_values(parameters);
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const ModelParameter& p = parameters[i];
    const ParameterUncertainty& u = p.uncertainty;
    double x = p.value;
    if (u.kind == UncertaintyKind::kRange) {
      x = u.lower + (u.upper - u.lower) * uniform01(generator);
    } else if (u.kind == UncertaintyKind::kNormal) {
      // Rejection keeps the normal's shape inside the bounds; the bounds
      // hold the value, so a draw lands inside with positive probability.
      constexpr int kMaxDraws = 1000;
      for (int draw = 0; draw < kMaxDraws; ++draw) {
        x = p.value + u.sd * standard_normal(generator);
        if (x >= p.lower && x <= p.upper) break;
      }
      x = std::clamp(x, p.lower, p.upper);
    }
    v[static_cast<Eigen::Index>(i)] = x;
  }
  return v;
}

}  // namespace aerotune
