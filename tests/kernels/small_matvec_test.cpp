// small_matvec against a plain loop that sums each row in column order: the
// same bits on every instruction set, for every row count around the
// register blocks' edges, and no write past y's end.
#include "kernels/small_matvec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace aerotune {
namespace {

using namespace kernels;

// Values whose products and sums all round: random magnitudes over many
// decades, both signs, and the odd signed zero.
std::vector<double> random_values(std::size_t count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> decade(-6, 6), pick(0, 40);
  std::vector<double> v(count);
  for (auto& e : v) {
    const int p = pick(rng);
    e = p == 0 ? 0.0 : p == 1 ? -0.0 : normal(rng) * std::pow(10.0, decade(rng));
  }
  return v;
}

std::vector<double> plain_loop(Eigen::Index m, Eigen::Index n, const double* a, Eigen::Index lda,
                               const double* x) {
  std::vector<double> y(static_cast<std::size_t>(m));
  for (Eigen::Index i = 0; i < m; ++i) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) s += a[i + j * lda] * x[j];
    y[static_cast<std::size_t>(i)] = s;
  }
  return y;
}

bool same_bits(double u, double v) { return std::memcmp(&u, &v, sizeof u) == 0; }

const MatvecIsa kIsas[] = {MatvecIsa::kScalar, MatvecIsa::kSse2, MatvecIsa::kAvx};

TEST(SmallMatvec, EveryInstructionSetGivesThePlainLoopsBits) {
  const double guard = 12345.678;
  int checked = 0;
  const Eigen::Index row_counts[] = {1,  2,  3,  4,  5,  6,  7,  8,  9,  15, 16,
                                     17, 18, 25, 31, 32, 33, 34, 47, 65, 70};
  for (Eigen::Index m : row_counts) {
    for (Eigen::Index n : {0, 1, 2, 7, 25, 34}) {
      const Eigen::Index lda = m + 3;  // padding rows the kernel must not read into y
      const auto a = random_values(static_cast<std::size_t>(lda * std::max<Eigen::Index>(n, 1)),
                                   static_cast<unsigned>(m * 100 + n));
      const auto x = random_values(static_cast<std::size_t>(std::max<Eigen::Index>(n, 1)),
                                   static_cast<unsigned>(m * 100 + n + 7));
      const auto expected = plain_loop(m, n, a.data(), lda, x.data());
      for (MatvecIsa isa : kIsas) {
        if (!small_matvec_available(isa)) continue;
        std::vector<double> y(static_cast<std::size_t>(m + 2), guard);
        small_matvec(isa, m, n, a.data(), lda, x.data(), y.data());
        for (std::size_t i = 0; i < static_cast<std::size_t>(m); ++i) {
          ASSERT_TRUE(same_bits(y[i], expected[i]))
              << "isa " << static_cast<int>(isa) << " m " << m << " n " << n << " row " << i << ": "
              << y[i] << " vs " << expected[i];
        }
        EXPECT_EQ(y[static_cast<std::size_t>(m)], guard);
        EXPECT_EQ(y[static_cast<std::size_t>(m + 1)], guard);
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 2 * 21 * 6);  // scalar and SSE2 everywhere on x86-64, AVX where present
}

TEST(SmallMatvec, DefaultEntryPointAndEigenOverloadAgree) {
  const Eigen::Index m = 25, n = 25;
  Eigen::MatrixXd a = Eigen::Map<const Eigen::MatrixXd>(random_values(m * n, 3).data(), m, n);
  const auto x = random_values(n, 4);
  const auto expected = plain_loop(m, n, a.data(), m, x.data());
  Eigen::VectorXd y(m);
  small_matvec(a, x.data(), y.data());
  for (Eigen::Index i = 0; i < m; ++i) {
    EXPECT_TRUE(same_bits(y(i), expected[static_cast<std::size_t>(i)])) << i;
  }
  // Eigen's column-major product sums in the same order; the tuner's
  // results did not move when it replaced that product. To rounding here.
  Eigen::VectorXd eigen_y = a * Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  EXPECT_LE((eigen_y - y).cwiseAbs().maxCoeff(), 1e-12 * eigen_y.cwiseAbs().maxCoeff());
}

TEST(SmallMatvec, NonFiniteValuesPropagateAsInThePlainLoop) {
  const Eigen::Index m = 9, n = 3;
  std::vector<double> a(m * n, 1.0), x = {1.0, std::numeric_limits<double>::infinity(), 2.0};
  a[4 + 1 * m] = 0.0;  // 0 * inf = NaN in row 4
  a[6 + 2 * m] = std::numeric_limits<double>::quiet_NaN();
  const auto expected = plain_loop(m, n, a.data(), m, x.data());
  std::vector<double> y(m);
  small_matvec(m, n, a.data(), m, x.data(), y.data());
  for (Eigen::Index i = 0; i < m; ++i) {
    const double e = expected[static_cast<std::size_t>(i)], v = y[static_cast<std::size_t>(i)];
    EXPECT_TRUE(std::isnan(e) ? std::isnan(v) : v == e) << i;
  }
  EXPECT_TRUE(std::isnan(y[4]));
  EXPECT_TRUE(std::isnan(y[6]));
  EXPECT_TRUE(std::isinf(y[0]));
}

TEST(SmallMatvec, AnInstructionSetOutsideTheListIsAnError) {
  const auto bogus = static_cast<MatvecIsa>(99);
  EXPECT_FALSE(small_matvec_available(bogus));
  double a = 1.0, x = 1.0, y = 0.0;
  EXPECT_THROW(small_matvec(bogus, 1, 1, &a, 1, &x, &y), std::invalid_argument);
  EXPECT_EQ(y, 0.0);
}

}  // namespace
}  // namespace aerotune
