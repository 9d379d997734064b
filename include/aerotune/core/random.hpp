// Seeded random streams that give the same numbers on every standard
// library and thread count: stream k of seed s depends only on (s, k), and
// uniforms and normals come from raw mt19937_64 bits (the standard fixes
// that engine's output, not its distributions').
#pragma once

#include <cstdint>
#include <random>

namespace aerotune {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
std::uint64_t splitmix64(std::uint64_t x);

// The generator of stream k: mt19937_64 seeded with splitmix64(splitmix64(seed) ^ k).
std::mt19937_64 stream_generator(std::uint64_t seed, std::uint64_t k);

// Uniform in [0, 1) from the top 53 bits of one draw.
double uniform01(std::mt19937_64& generator);

// Standard normal by the Box-Muller transform of two uniform01 draws
// (u1 mapped to (0, 1] so the logarithm is finite).
double standard_normal(std::mt19937_64& generator);

}  // namespace aerotune
