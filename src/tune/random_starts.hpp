// Seeded start points. Start k's stream depends only on (seed, k), so a
// start's point is the same whichever thread runs it and however many
// starts there are. Uniforms come from raw mt19937_64 bits (the standard
// fixes its output sequence; std::uniform_real_distribution differs between
// standard libraries).
#pragma once

#include <cstdint>
#include <random>

#include "aerotune/core/random.hpp"
#include "tune/parameter_scaling.hpp"

namespace aerotune::tune_detail {

using aerotune::splitmix64;
using aerotune::uniform01;

// The generator of start k: stream k of the seed (core/random.hpp).
inline std::mt19937_64 start_generator(std::uint64_t seed, std::uint64_t k) {
  return stream_generator(seed, k);
}

// Start point of start k in optimiser space. k = 0: the scaled start values
// `y0`. k >= 1: y_i uniform in [y0_i - spread (y0_i - y_lower_i), y0_i +
// spread (y_upper_i - y0_i)], an infinite side replaced by y0_i -+
// half_width (and the result kept inside the bounds).
Eigen::VectorXd start_point(const VariableScaling& scaling, const Eigen::VectorXd& y0,
                            std::uint64_t seed, int k, double half_width, double spread = 1.0);

}  // namespace aerotune::tune_detail
