// frequency_response, its derivative and its lanes form allocate nothing
// once warmed up.
// Counts every malloc in this test binary (operator new and Eigen both end in
// malloc); not under AddressSanitizer, which owns malloc itself.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <vector>

#include "aerotune/blocks/factory.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define AEROTUNE_COUNT_MALLOC 0
#else
#define AEROTUNE_COUNT_MALLOC 1
#endif

#if AEROTUNE_COUNT_MALLOC
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_mallocs{0};
}  // namespace

extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1);
  return __libc_malloc(size);
}
#endif

namespace aerotune {
namespace {

TEST(Allocation, FrequencyResponseIsAllocationFreeAfterWarmUp) {
#if !AEROTUNE_COUNT_MALLOC
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  // The counter must see allocations at all, or the check below means nothing.
  g_mallocs = 0;
  g_counting = true;
  void* probe = std::malloc(64);
  auto* vec = new std::vector<double>(100);
  g_counting = false;
  std::free(probe);
  delete vec;
  ASSERT_GE(g_mallocs.load(), 2);

  // A plant large enough for Eigen's blocked paths, and every controller block.
  const int n = 24;
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n) - 6.0 * Eigen::MatrixXd::Identity(n, n);
  StateSpace model(a, Eigen::MatrixXd::Random(n, 4), Eigen::MatrixXd::Random(7, n),
                   Eigen::MatrixXd::Zero(7, 4));
  for (const auto& type : block_type_names()) {
    BlockSpec spec;
    spec.type = type;
    spec.name = "b";
    spec.sample_time = 0.01;
    if (type == "sum") spec.signs = {1.0, -1.0, 1.0};
    if (type == "plant") spec.model = model;
    const auto block = make_block(spec);
    Eigen::MatrixXcd g, dg;
    const std::complex<double> z0 = std::polar(1.0, 0.2);
    block->frequency_response(z0, g);
    for (int p = 0; p < block->num_parameters(); ++p) block->frequency_response_derivative(z0, p, dg);
    if (block->num_parameters() == 0) dg = g;
    // The grid sweep's lanes: sixteen points, into storage sized once.
    double z_re[16], z_im[16];
    for (int l = 0; l < 16; ++l) {
      z_re[l] = std::cos(0.1 * (l + 1));
      z_im[l] = std::sin(0.1 * (l + 1));
    }
    std::vector<double> lanes_re(g.size() * 16), lanes_im(g.size() * 16);
    block->frequency_response_lanes(z_re, z_im, 16, lanes_re.data(), lanes_im.data());

    g_mallocs = 0;
    g_counting = true;
    for (int k = 1; k < 20; ++k) {
      const std::complex<double> z = std::polar(1.0, 0.15 * k);
      block->frequency_response(z, g);
      for (int p = 0; p < block->num_parameters(); ++p) {
        block->frequency_response_derivative(z, p, dg);
      }
      block->frequency_response_lanes(z_re, z_im, 16, lanes_re.data(), lanes_im.data());
    }
    g_counting = false;
    EXPECT_EQ(g_mallocs.load(), 0) << type;
  }
#endif
}

}  // namespace
}  // namespace aerotune
