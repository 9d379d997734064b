// Block::frequency_response_lanes against frequency_response, bit for bit,
// for every registered block type: four points per vector for one- and
// two-state blocks, the point-by-point path for the rest. A one-ulp change
// of one lane's z must show in that lane alone.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <random>
#include <vector>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

using Complex = std::complex<double>;

std::unique_ptr<Block> block_of(const std::string& type, std::mt19937& rng) {
  BlockSpec spec;
  spec.type = type;
  spec.name = "b";
  spec.sample_time = 0.01;
  if (type == "sum") spec.signs = {1.0, -1.0, 1.0};
  if (type == "plant") {
    Eigen::MatrixXd a(3, 3);
    a << 0.5, 0.1, 0.0, -0.2, 0.7, 0.1, 0.0, 0.3, 0.2;
    spec.model = StateSpace(a, Eigen::MatrixXd::Ones(3, 2), Eigen::MatrixXd::Ones(2, 3),
                            Eigen::MatrixXd::Zero(2, 2), 0.01);
  }
  auto block = make_block(spec);
  // Parameters away from their defaults, so that no entry is a round number.
  std::uniform_real_distribution<double> scale(0.7, 1.3);
  for (int p = 0; p < block->num_parameters(); ++p) {
    const double v = block->parameters()[p].value;
    try {
      block->set_parameter(p, v == 0.0 ? 0.1 * scale(rng) : v * scale(rng));
    } catch (const InputError&) {
      // A value outside the parameter's range keeps the default.
    }
  }
  return block;
}

TEST(BlockLanes, EveryTypeGivesFrequencyResponseBits) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.001, M_PI - 0.001);
  constexpr int kCount = 16;
  int stateful = 0;
  for (const auto& type : block_type_names()) {
    const auto block = block_of(type, rng);
    double z_re[kCount], z_im[kCount];
    for (int l = 0; l < kCount; ++l) {
      // On the unit circle and, for some lanes, off it (a refined search
      // point is on it; the formula must not depend on |z| = 1).
      const Complex z = std::polar(l % 5 == 4 ? 1.1 : 1.0, angle(rng));
      z_re[l] = z.real();
      z_im[l] = z.imag();
    }
    const std::size_t p = block->outputs().size(), m = block->inputs().size();
    std::vector<double> re(p * m * kCount), im(p * m * kCount);
    block->frequency_response_lanes(z_re, z_im, kCount, re.data(), im.data());
    Eigen::MatrixXcd g;
    for (int l = 0; l < kCount; ++l) {
      block->frequency_response(Complex(z_re[l], z_im[l]), g);
      for (std::size_t i = 0; i < p; ++i) {
        for (std::size_t j = 0; j < m; ++j) {
          const std::size_t at = (i * m + j) * kCount + l;
          const double want_re = g(i, j).real(), want_im = g(i, j).imag();
          EXPECT_EQ(std::memcmp(&re[at], &want_re, sizeof(double)), 0)
              << type << " lane " << l << " (" << i << ", " << j << "): " << re[at] << " vs "
              << want_re;
          EXPECT_EQ(std::memcmp(&im[at], &want_im, sizeof(double)), 0)
              << type << " lane " << l << " (" << i << ", " << j << "): " << im[at] << " vs "
              << want_im;
        }
      }
    }
    if (block->constant_response() == nullptr) ++stateful;
    // The lanes are independent: one lane's z moved by an ulp moves that
    // lane's response only.
    std::vector<double> re2(re.size()), im2(im.size());
    z_re[3] = std::nextafter(z_re[3], 2.0);
    block->frequency_response_lanes(z_re, z_im, kCount, re2.data(), im2.data());
    for (std::size_t e = 0; e < p * m; ++e) {
      for (int l = 0; l < kCount; ++l) {
        if (l == 3) continue;
        EXPECT_EQ(re2[e * kCount + l], re[e * kCount + l]) << type << " lane " << l;
      }
    }
  }
  EXPECT_GE(stateful, 6);  // the one- and two-state types and the plant
}

TEST(BlockLanes, RejectsALaneCountNotAMultipleOfFour) {
  std::mt19937 rng(1);
  const auto block = block_of("pid", rng);
  double z_re[6] = {1, 0, 1, 0, 1, 0}, z_im[6] = {0, 1, 0, 1, 0, 1};
  std::vector<double> re(64), im(64);
  EXPECT_THROW(block->frequency_response_lanes(z_re, z_im, 6, re.data(), im.data()), Error);
}

}  // namespace
}  // namespace aerotune
