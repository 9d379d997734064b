#include "aerotune/blocks/tunable_tf.hpp"

#include <fmt/format.h>

#include <cmath>

#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
constexpr int kMaxOrder = 16;

double binomial(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}
}  // namespace

const std::vector<BlockOptionInfo>& TunableTfBlock::option_info() {
  static const std::vector<BlockOptionInfo> o = {
      {"numerator", "1", {}, "m, the numerator order, 0..n"},
      {"denominator", "2", {}, "n, the denominator order (number of states), 1..16"}};
  return o;
}

std::pair<int, int> TunableTfBlock::orders_of(const BlockOptions& options) {
  const int n = options.integer("denominator", 1, kMaxOrder, 2);
  const int m = options.integer("numerator", 0, n, std::min(1, n));
  return {m, n};
}

std::vector<Parameter> TunableTfBlock::default_parameters(int m, int n) {
  std::vector<Parameter> p;
  // (z - 0.5)^n = sum_i binom(n, i) (-0.5)^i z^(n - i).
  for (int i = 1; i <= n; ++i) {
    p.push_back({fmt::format("den{}", i), binomial(n, i) * std::pow(-0.5, i), true, -1e300, 1e300, "",
                 fmt::format("denominator coefficient of z^{}", n - i)});
  }
  for (int j = 0; j <= m; ++j) {
    p.push_back({fmt::format("num{}", j), j == m ? std::pow(0.5, n) : 0.0, true, -1e300, 1e300, "",
                 fmt::format("numerator coefficient of z^{}", m - j)});
  }
  return p;
}

TunableTfBlock::TunableTfBlock(std::string name, double sample_time,
                               std::vector<Parameter> parameters, const BlockOptions& options)
    : Block(std::move(name), sample_time, {{"in", ""}}, {{"out", ""}},
            blocks_detail::checked_parameters(
                std::move(parameters),
                default_parameters(orders_of(options).first, orders_of(options).second), kType)) {
  options.check(option_info());
  std::tie(m_, n_) = orders_of(options);
  rebuild();
}

OptionValues TunableTfBlock::option_values() const {
  OptionValues v;
  if (m_ != 1) v.emplace_back("numerator", std::to_string(m_));
  if (n_ != 2) v.emplace_back("denominator", std::to_string(n_));
  return v;
}

// Controllable canonical form: A's first row -a, ones below the diagonal,
// B = e1; with the numerator as beta_0 z^n + ... + beta_n (beta_{n-m+j} =
// b_j), D = beta_0 and C_i = beta_i - beta_0 a_i.
StateSpace TunableTfBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  const int n = n_, m = m_;
  Eigen::VectorXd a(n), beta = Eigen::VectorXd::Zero(n + 1);
  for (int i = 0; i < n; ++i) a(i) = value(i);
  for (int j = 0; j <= m; ++j) beta(n - m + j) = value(n + j);
  Eigen::MatrixXd am = Eigen::MatrixXd::Zero(n, n), b = Eigen::MatrixXd::Zero(n, 1),
                  c(1, n), d(1, 1);
  am.row(0) = -a.transpose();
  for (int i = 1; i < n; ++i) am(i, i - 1) = 1.0;
  b(0, 0) = 1.0;
  for (int i = 0; i < n; ++i) c(0, i) = beta(i + 1) - beta(0) * a(i);
  d(0, 0) = beta(0);
  for (int i = 0; i < n; ++i) {
    RealizationDerivative& r = derivatives[i];
    r.da = Eigen::MatrixXd::Zero(n, n);
    r.da(0, i) = -1.0;
    r.dc = Eigen::MatrixXd::Zero(1, n);
    r.dc(0, i) = -beta(0);
  }
  for (int j = 0; j <= m; ++j) {
    RealizationDerivative& r = derivatives[n + j];
    const int i = n - m + j;
    r.dc = Eigen::MatrixXd::Zero(1, n);
    if (i == 0) {
      r.dc = -a.transpose();
      r.dd = Eigen::MatrixXd::Ones(1, 1);
    } else {
      r.dc(0, i - 1) = 1.0;
    }
  }
  Channels states;
  for (int i = 1; i <= n; ++i) states.push_back({"x" + std::to_string(i), ""});
  return StateSpace(am, b, c, d, sample_time(), states, inputs(), outputs());
}

}  // namespace aerotune
