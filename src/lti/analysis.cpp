#include "aerotune/lti/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/state_blocks.hpp"

namespace aerotune {

namespace {

using Complex = std::complex<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Relative size below which a singular value or a Krylov residual counts as
// zero: sqrt(eps), as MATLAB's minreal. Deciding that a subspace is invariant
// is ill-conditioned: on identified flight models rounding leaves Krylov
// residuals around 1e-11..1e-9 |A| where the structure says zero, while
// genuine ones are orders of magnitude larger.
constexpr double kRankTolerance = 1.4901161193847656e-08;

// By the strongly connected blocks of A's pattern: a large plant whose
// modes A does not couple costs the blocks' QR iterations, not A's.
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& a) { return eigenvalues_by_blocks(a); }

// Real part of the equivalent continuous pole s = log(z)/Ts (z = 0 -> -inf).
double continuous_real_part(const Complex& lambda, double ts) {
  if (ts <= 0.0) return lambda.real();
  const double r = std::abs(lambda);
  return r == 0.0 ? -kInf : std::log(r) / ts;
}

// Orthonormal basis of the smallest A-invariant subspace that contains v,
// span{v, A v, A^2 v, ...}, by Arnoldi with full re-orthogonalisation.
// A start vector no larger than kRankTolerance * reference (its size before
// a projection) counts as zero: rounding left it, not the system.
Eigen::MatrixXd krylov_basis(const Eigen::MatrixXd& a, const Eigen::VectorXd& v, double tol,
                             double reference) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd basis(n, n);
  const double norm = v.norm();
  if (norm == 0.0 || norm <= kRankTolerance * reference || n == 0) return Eigen::MatrixXd(n, 0);
  basis.col(0) = v / norm;
  Eigen::Index k = 1;
  Eigen::VectorXd w(n);
  while (k < n) {
    w.noalias() = a * basis.col(k - 1);
    for (int pass = 0; pass < 2; ++pass) {
      const Eigen::VectorXd coefficients = basis.leftCols(k).transpose() * w;
      w.noalias() -= basis.leftCols(k) * coefficients;
    }
    const double h = w.norm();
    if (h <= tol) break;  // the subspace is invariant: the rest is unreachable
    basis.col(k++) = w / h;
  }
  return basis.leftCols(k);
}

// sigma_min(m) <= tol * scale (m square, n >= 1).
bool is_singular(const Eigen::MatrixXd& m, double scale) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
  const auto& sigma = svd.singularValues();
  return sigma(sigma.size() - 1) <= kRankTolerance * scale;
}

}  // namespace

namespace {

// An eigenvalue of an A of sample time ts (0: continuous) with its natural
// frequency and damping.
Pole pole_of(const Complex& value, double ts) {
  Pole pole;
  pole.value = value;
  if (ts > 0.0 && pole.value == 0.0) {
    pole.wn_rad_s = kInf;  // log(0) = -inf: infinitely fast, perfectly damped
    pole.zeta = 1.0;
  } else {
    const Complex s = ts > 0.0 ? std::log(pole.value) / ts : pole.value;
    pole.wn_rad_s = std::abs(s);
    pole.zeta = pole.wn_rad_s == 0.0 ? 0.0 : -s.real() / pole.wn_rad_s;
  }
  return pole;
}

}  // namespace

std::vector<Pole> poles(const StateSpace& sys) {
  return poles_from_eigenvalues(eigenvalues(sys.a()), sys.sample_time());
}

std::vector<Pole> poles_from_eigenvalues(const Eigen::VectorXcd& lambda, double ts) {
  std::vector<Pole> result;
  result.reserve(lambda.size());
  for (Eigen::Index i = 0; i < lambda.size(); ++i) result.push_back(pole_of(lambda(i), ts));
  // Real part last, so that the order is total and the same on every run.
  std::stable_sort(result.begin(), result.end(), [](const Pole& x, const Pole& y) {
    if (x.wn_rad_s != y.wn_rad_s) return x.wn_rad_s < y.wn_rad_s;
    if (x.value.imag() != y.value.imag()) return x.value.imag() < y.value.imag();
    return x.value.real() < y.value.real();
  });
  return result;
}

std::vector<Pole> unstable_poles_of_channel(const StateSpace& sys, int input,
                                            const std::vector<int>& outputs) {
  const auto unstable = [&sys](const Pole& p) {
    return sys.is_discrete() ? std::abs(p.value) >= 1.0 : p.value.real() >= 0.0;
  };
  std::vector<Pole> out;
  const std::vector<Pole> all = poles(sys);
  if (std::none_of(all.begin(), all.end(), unstable)) return out;
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(sys.a(), /*computeEigenvectors=*/true);
  if (solver.info() != Eigen::Success) {
    throw NumericalError("unstable poles: the eigenvector computation did not converge");
  }
  const Eigen::MatrixXcd v = solver.eigenvectors();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(v);
  const bool conditioned = std::isfinite(lu.rcond()) && lu.rcond() > 1e-12;
  const Eigen::MatrixXcd w_h = conditioned ? lu.inverse() : Eigen::MatrixXcd();  // rows: w_i^H
  const Eigen::VectorXcd b = sys.b().col(input).cast<Complex>();
  const Eigen::VectorXcd lambda = solver.eigenvalues();
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    Pole p;
    p.value = lambda(i);
    if (!unstable(p)) continue;
    const bool seen = !conditioned || channel_sees_pole(v.col(i), w_h.row(i).adjoint(), sys, input, outputs);
    if (seen) out.push_back(pole_of(p.value, sys.sample_time()));
  }
  return out;
}

bool is_stable(const std::vector<Pole>& poles, double sample_time, double min_decay) {
  if (!std::isfinite(min_decay) || min_decay < 0.0) {
    throw InputError(fmt::format("is_stable: min_decay = {} 1/s must be finite and >= 0",
                                 min_decay));
  }
  const double abscissa = spectral_abscissa(poles, sample_time);
  return abscissa < 0.0 && abscissa <= -min_decay;
}

bool channel_sees_pole(const Eigen::VectorXcd& right, const Eigen::VectorXcd& left,
                       const StateSpace& sys, int input, const std::vector<int>& outputs) {
  const Eigen::VectorXcd b = sys.b().col(input).cast<Complex>();
  const double excited = std::abs(left.dot(b));  // |w^H b|
  for (int o : outputs) {
    const Eigen::RowVectorXcd c = sys.c().row(o).cast<Complex>();
    const double shown = std::abs((c * right)(0));
    const double scale = left.norm() * b.norm() * c.norm() * right.norm();
    if (scale > 0.0 && excited * shown > 1e-9 * scale) return true;
  }
  return false;
}

double spectral_abscissa(const StateSpace& sys) {
  const Eigen::VectorXcd lambda = eigenvalues(sys.a());
  double abscissa = -kInf;
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    abscissa = std::max(abscissa, continuous_real_part(lambda(i), sys.sample_time()));
  }
  return abscissa;
}

double spectral_abscissa(const std::vector<Pole>& poles, double ts) {
  double abscissa = -kInf;
  for (const Pole& p : poles) abscissa = std::max(abscissa, continuous_real_part(p.value, ts));
  return abscissa;
}

double spectral_radius(const StateSpace& sys) {
  const Eigen::VectorXcd lambda = eigenvalues(sys.a());
  double radius = 0.0;
  for (Eigen::Index i = 0; i < lambda.size(); ++i) radius = std::max(radius, std::abs(lambda(i)));
  return radius;
}

double spectral_radius(const std::vector<Pole>& poles) {
  double radius = 0.0;
  for (const Pole& p : poles) radius = std::max(radius, std::abs(p.value));
  return radius;
}

bool is_stable(const StateSpace& sys, double min_decay) {
  if (!std::isfinite(min_decay) || min_decay < 0.0) {
    throw InputError(fmt::format("is_stable: min_decay = {} 1/s must be finite and >= 0",
                                 min_decay));
  }
  const double abscissa = spectral_abscissa(sys);
  return abscissa < 0.0 && abscissa <= -min_decay;
}

Eigen::MatrixXd dc_gain(const StateSpace& sys) {
  const int n = sys.num_states();
  const int m = sys.num_inputs();
  const int p = sys.num_outputs();
  Eigen::MatrixXd gain = sys.d();
  if (n == 0) return gain;
  const bool discrete = sys.is_discrete();
  const Eigen::MatrixXd& a = sys.a();
  // G(0) = D - C A^-1 B, G(1) = D + C (I - A)^-1 B: both D + C M^-1 B.
  const Eigen::MatrixXd m_full =
      discrete ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(n, n) - a) : Eigen::MatrixXd(-a);
  const double scale = std::max(m_full.norm(), a.norm());
  if (!is_singular(m_full, scale)) {
    gain += sys.c() * m_full.partialPivLu().solve(sys.b());
    return gain;
  }
  // A pole at s = 0 (z = 1): whether it reaches channel (i, j) depends on
  // that channel's minimal realisation. Keep the part reachable from b_j
  // (controllable subspace), then the part seen by c_i (observable subspace).
  const double tol = kRankTolerance * std::max(a.norm(), std::numeric_limits<double>::min());
  for (int j = 0; j < m; ++j) {
    const Eigen::MatrixXd v = krylov_basis(a, sys.b().col(j), tol, 0.0);
    const Eigen::MatrixXd a_c = v.transpose() * a * v;
    const Eigen::VectorXd b_c = v.transpose() * sys.b().col(j);
    for (int i = 0; i < p; ++i) {
      const Eigen::RowVectorXd c_c = sys.c().row(i) * v;
      const Eigen::MatrixXd w =
          krylov_basis(a_c.transpose(), c_c.transpose(), tol, sys.c().row(i).norm());
      const Eigen::Index k = w.cols();
      if (k == 0) continue;  // no dynamics in this channel: G_ij = D_ij
      const Eigen::MatrixXd a_o = w.transpose() * a_c * w;
      const Eigen::VectorXd b_o = w.transpose() * b_c;
      const Eigen::RowVectorXd c_o = c_c * w;
      const Eigen::MatrixXd m_o =
          discrete ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(k, k) - a_o) : Eigen::MatrixXd(-a_o);
      if (is_singular(m_o, scale)) {
        gain(i, j) = kInf;
      } else {
        gain(i, j) += c_o.dot(m_o.partialPivLu().solve(b_o));
      }
    }
  }
  return gain;
}

}  // namespace aerotune
