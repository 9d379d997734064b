// Seeded start points. Start k's stream depends only on (seed, k), so a
// start's point is the same whichever thread runs it and however many
// starts there are. Uniforms come from raw mt19937_64 bits (the standard
// fixes its output sequence; std::uniform_real_distribution differs between
// standard libraries).
#pragma once

#include <cstdint>
#include <random>

#include "tune/parameter_scaling.hpp"

namespace aerotune::tune_detail {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
std::uint64_t splitmix64(std::uint64_t x);

// The generator of start k: mt19937_64 seeded with splitmix64(splitmix64(seed) ^ k).
std::mt19937_64 start_generator(std::uint64_t seed, std::uint64_t k);

// Uniform in [0, 1) from the top 53 bits of one draw.
double uniform01(std::mt19937_64& generator);

// Start point of start k in optimiser space. k = 0: the scaled start values
// `y0`. k >= 1: y_i uniform in [y0_i - spread (y0_i - y_lower_i), y0_i +
// spread (y_upper_i - y0_i)], an infinite side replaced by y0_i -+
// half_width (and the result kept inside the bounds).
Eigen::VectorXd start_point(const VariableScaling& scaling, const Eigen::VectorXd& y0,
                            std::uint64_t seed, int k, double half_width, double spread = 1.0);

}  // namespace aerotune::tune_detail
