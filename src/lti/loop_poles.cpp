#include "aerotune/lti/loop_poles.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>

#include "aerotune/core/constants.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/lti/state_blocks.hpp"
#include "kernels/complex_arithmetic.hpp"
#include "lti/modal_residues.hpp"

namespace aerotune {

namespace {

using Complex = std::complex<double>;

// The modal form's conditioning limit: the frequency evaluator's.
constexpr double kMaxCondition = FrequencyResponseEvaluator::kMaxModalCondition;
// X, Y, Z must reproduce A_cl's blocks to this relative size (rounding of
// forming the closed loop leaves ~eps; anything larger is structure).
constexpr double kStructureTolerance = 1e-9;
// A root's iteration stops when its correction is below this relative size.
constexpr double kConverged = 1e-13;
constexpr int kMaxSweeps = 200;

}  // namespace

struct LoopPoles::Plant {
  int n = 0, nu = 0, ny = 0;
  std::vector<int> modal;  // plant states in modal form, ascending
  std::vector<int> rest;   // the others
  std::vector<lti_detail::ModalTerm> terms;
  Eigen::MatrixXd residues;          // (ny nu) x modal, column-major per term
  std::vector<Complex> poles;        // of the modal blocks, both members of a pair
  Eigen::MatrixXd b_m, c_m;          // B's modal rows, C's modal columns
  // The modal blocks, in the positions of `modal`, for A_m and the
  // per-block solves of the eigenvectors.
  struct Block {
    std::vector<int> at;  // positions in `modal`
    Eigen::MatrixXd a, b, c;
  };
  std::vector<Block> blocks;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_b, qr_ct;  // of b_m and c_m^T
};

struct LoopPoles::Loop {
  std::vector<int> modal_at;  // A_cl index of each modal state
  std::vector<int> rest_at;   // A_cl indices of r
  std::vector<int> outside;   // A_cl indices of o
  int size = 0;
  Eigen::MatrixXd w, x, y, z;  // W (nr x nr), X (nu x ny), Y (nu x nr), Z (nr x ny)
  Eigen::VectorXcd w_poles;    // eigenvalues of W
  // The o block and its couplings: a_os = A_cl(o, r + p), a_so = A_cl(r + p, o),
  // the columns and rows in the order of modal_at then rest_at.
  Eigen::MatrixXd a_oo, a_os, a_so;
  Eigen::VectorXcd outside_values;
  Eigen::MatrixXcd outside_right, outside_left;  // eigenvectors of a_oo (columns; left: w, not w^H)
  double residual = 0.0;                         // relative, of X, Y, Z
};

LoopPoles::LoopPoles(const StateSpace& plant) {
  auto p = std::make_shared<Plant>();
  p->n = plant.num_states();
  p->nu = plant.num_inputs();
  p->ny = plant.num_outputs();
  const auto& a = plant.a();
  for (const std::vector<int>& states : decoupled_blocks(a)) {
    Plant::Block block;
    block.a = a(states, states);
    block.b = plant.b()(states, Eigen::all);
    block.c = plant.c()(Eigen::all, states);
    const std::size_t before = p->terms.size();
    if (!lti_detail::append_modal_residues(block.a, block.b, block.c, kMaxCondition, p->terms,
                                           p->residues)) {
      p->rest.insert(p->rest.end(), states.begin(), states.end());
      continue;
    }
    for (std::size_t t = before; t < p->terms.size(); ++t) {
      const lti_detail::ModalTerm& m = p->terms[t];
      p->poles.emplace_back(m.re, m.im);
      if (m.pair) p->poles.emplace_back(m.re, -m.im);
    }
    for (int s : states) {
      block.at.push_back(static_cast<int>(p->modal.size()));
      p->modal.push_back(s);
    }
    p->blocks.push_back(std::move(block));
  }
  std::sort(p->rest.begin(), p->rest.end());
  p->b_m = plant.b()(p->modal, Eigen::all);
  p->c_m = plant.c()(Eigen::all, p->modal);
  p->qr_b.compute(p->b_m);
  p->qr_ct.compute(p->c_m.transpose());
  plant_ = std::move(p);
}

LoopPoles::~LoopPoles() = default;

LoopPoles::LoopPoles(const LoopPoles& other)
    : plant_(other.plant_), loop_(other.loop_ ? std::make_unique<Loop>(*other.loop_) : nullptr) {}

int LoopPoles::num_plant_states() const { return plant_->n; }
int LoopPoles::num_modal_states() const { return static_cast<int>(plant_->modal.size()); }

const std::vector<int>& LoopPoles::outside_states() const {
  static const std::vector<int> none;
  return loop_ ? loop_->outside : none;
}

namespace {

// The states reachable from `seeds` through A's pattern (x_j reads x_i:
// i -> j), or, backward, those that reach them.
std::vector<char> reach(const Eigen::MatrixXd& a, const std::vector<int>& seeds, bool forward) {
  const int n = static_cast<int>(a.rows());
  std::vector<char> mark(n, 0);
  std::vector<int> stack;
  for (int s : seeds) {
    if (!mark[s]) {
      mark[s] = 1;
      stack.push_back(s);
    }
  }
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int j = 0; j < n; ++j) {
      if (mark[j] || (forward ? a(j, i) : a(i, j)) == 0.0) continue;
      mark[j] = 1;
      stack.push_back(j);
    }
  }
  return mark;
}

}  // namespace

bool LoopPoles::set_loop(const Eigen::MatrixXd& a_cl, int first) {
  const Plant& p = *plant_;
  const int n_cl = static_cast<int>(a_cl.rows());
  loop_.reset();
  if (first < 0 || first + p.n > n_cl || p.modal.empty()) return false;
  auto l = std::make_unique<Loop>();
  l->size = n_cl;
  std::vector<char> modal(n_cl, 0);
  for (int s : p.modal) {
    l->modal_at.push_back(first + s);
    modal[first + s] = 1;
  }
  // r: on a cycle through the modal states (reached from them and reaching
  // them); o: the others. No cycle passes through both o and r + p, so
  // A_cl is block triangular between them.
  const std::vector<char> from = reach(a_cl, l->modal_at, true);
  const std::vector<char> to = reach(a_cl, l->modal_at, false);
  for (int i = 0; i < n_cl; ++i) {
    if (modal[i]) continue;
    (from[i] && to[i] ? l->rest_at : l->outside).push_back(i);
  }
  std::vector<int> loop_states = l->modal_at;
  loop_states.insert(loop_states.end(), l->rest_at.begin(), l->rest_at.end());
  l->a_oo = a_cl(l->outside, l->outside);
  l->a_os = a_cl(l->outside, loop_states);
  l->a_so = a_cl(loop_states, l->outside);

  l->w = a_cl(l->rest_at, l->rest_at);
  const Eigen::MatrixXd zc = a_cl(l->rest_at, l->modal_at);  // Z C
  const Eigen::MatrixXd yb = a_cl(l->modal_at, l->rest_at);  // B Y
  Eigen::MatrixXd delta = a_cl(l->modal_at, l->modal_at);   // A + B X C
  double a_norm2 = 0.0;
  for (const Plant::Block& block : p.blocks) {
    delta(block.at, block.at) -= block.a;
    a_norm2 += block.a.squaredNorm();
  }
  l->y = p.qr_b.solve(yb);
  l->z = p.qr_ct.solve(zc.transpose()).transpose();
  const Eigen::MatrixXd x1 = p.qr_b.solve(delta);  // X C
  l->x = p.qr_ct.solve(x1.transpose()).transpose();
  const double scale = std::sqrt(a_norm2 + delta.squaredNorm() + yb.squaredNorm() + zc.squaredNorm());
  const double residual = std::sqrt((yb - p.b_m * l->y).squaredNorm() +
                                    (zc - l->z * p.c_m).squaredNorm() +
                                    (delta - p.b_m * (l->x * p.c_m)).squaredNorm());
  if (!(residual <= kStructureTolerance * scale)) return false;
  l->residual = scale > 0.0 ? residual / scale : 0.0;
  if (l->w.rows() > 0) {
    const Eigen::EigenSolver<Eigen::MatrixXd> solver(l->w, false);
    if (solver.info() != Eigen::Success) return false;
    l->w_poles = solver.eigenvalues();
  }
  if (l->a_oo.rows() > 0) {
    const Eigen::EigenSolver<Eigen::MatrixXd> solver(l->a_oo, true);
    if (solver.info() != Eigen::Success) return false;
    l->outside_values = solver.eigenvalues();
    l->outside_right = solver.eigenvectors();
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(l->outside_right);
    l->outside_left = lu.inverse().adjoint();  // columns: w with w^H v = 1
  }
  loop_ = std::move(l);
  return true;
}

double LoopPoles::structure_residual() const { return loop_ ? loop_->residual : INFINITY; }

void LoopPoles::apply(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  const Plant& p = *plant_;
  const Loop& l = *loop_;
  const Eigen::Index nm = static_cast<Eigen::Index>(l.modal_at.size());
  out.setZero(l.size);
  const Eigen::VectorXd x_m = x(l.modal_at), x_r = x(l.rest_at);
  const Eigen::VectorXd cx = p.c_m * x_m;  // the plant's outputs
  // Modal rows: A x_m block by block, + B (Y x_r + X C x_m).
  Eigen::VectorXd y_m = p.b_m * (l.y * x_r + l.x * cx);
  for (const Plant::Block& block : p.blocks) y_m(block.at) += block.a * x_m(block.at);
  Eigen::VectorXd y_r = l.w * x_r + l.z * cx;
  if (!l.outside.empty()) {
    const Eigen::VectorXd x_o = x(l.outside);
    Eigen::VectorXd x_loop(nm + x_r.size());
    x_loop << x_m, x_r;
    const Eigen::VectorXd from_o = l.a_so * x_o;
    y_m += from_o.head(nm);
    y_r += from_o.tail(x_r.size());
    out(l.outside) = l.a_oo * x_o + l.a_os * x_loop;
  }
  out(l.modal_at) = y_m;
  out(l.rest_at) = y_r;
}

namespace {

// P(z) = C (zI - A)^-1 B over the modal terms, its derivative, and
// tr (zI - A)^-1 = sum 1 / (z - pole).
void plant_at(const std::vector<lti_detail::ModalTerm>& terms, const Eigen::MatrixXd& residues,
              Complex z, Eigen::MatrixXcd& g, Eigen::MatrixXcd& dg, Complex& trace) {
  const Eigen::Index pm = g.size();
  g.setZero();
  dg.setZero();
  trace = 0.0;
  Complex* go = g.data();
  Complex* dgo = dg.data();
  // The plain complex formulas (kernels/complex_arithmetic.hpp): this is
  // the iteration's inner loop, and std::complex's division its largest cost.
  using kernels::complex_mul;
  using kernels::complex_reciprocal;
  for (const lti_detail::ModalTerm& t : terms) {
    const double* n1 = residues.data() + static_cast<Eigen::Index>(t.first) * pm;
    const Complex w = z - t.re;
    if (!t.pair) {
      const Complex q = complex_reciprocal(w);
      const Complex q2 = -complex_mul(q, q);
      trace += q;
      for (Eigen::Index e = 0; e < pm; ++e) {
        go[e] += n1[e] * q;
        dgo[e] += n1[e] * q2;
      }
      continue;
    }
    // ((z - u) N1 + N2) / ((z - u)^2 + v^2); d/dz = (N1 (v^2 - w^2) - 2 w N2) / det^2.
    const double v = t.im;
    const Complex det = complex_mul(w - Complex(0.0, v), w + Complex(0.0, v));
    const Complex beta = complex_reciprocal(det);
    const Complex alpha = complex_mul(w, beta);
    const Complex beta2 = complex_mul(beta, beta);
    const Complex d1 = complex_mul(v * v - complex_mul(w, w), beta2), d2 = -2.0 * complex_mul(w, beta2);
    trace += 2.0 * alpha;
    const double* n2 = n1 + pm;
    for (Eigen::Index e = 0; e < pm; ++e) {
      go[e] += n1[e] * alpha + n2[e] * beta;
      dgo[e] += n1[e] * d1 + n2[e] * d2;
    }
  }
}

}  // namespace

bool LoopPoles::eigenvalues(Eigen::VectorXcd& values, const Eigen::VectorXcd& starts,
                            LoopPolesSummary* summary) const {
  if (!loop_) return false;
  const Plant& p = *plant_;
  const Loop& l = *loop_;
  const int n_cl = static_cast<int>(l.modal_at.size() + l.rest_at.size());  // roots iterated
  const Eigen::Index nr = l.w.rows();
  // Starts: the given ones, else the open-loop poles; each moved off by a
  // small complex step, so that none sits exactly on a pole of P or K (or
  // on the real axis, which a real start could not leave).
  Eigen::VectorXcd z(n_cl);
  const bool warm = starts.size() == l.size;
  if (warm) {
    z = starts.head(n_cl);
  } else {
    int k = 0;
    for (const Complex& a : p.poles) z(k++) = a;
    for (Eigen::Index j = 0; j < l.w_poles.size(); ++j) z(k++) = l.w_poles(j);
  }
  const double offset = warm ? 1e-9 : 1e-6;
  for (int k = 0; k < n_cl; ++k) {
    const double angle = 0.4 + kTwoPi * k / n_cl;
    z(k) += offset * (1.0 + std::abs(z(k))) * Complex(std::cos(angle), std::sin(angle));
  }

  Eigen::MatrixXcd g(p.ny, p.nu), dg(p.ny, p.nu), k_z(p.nu, p.ny), dk(p.nu, p.ny);
  Eigen::MatrixXcd m(p.nu, p.nu), dm(p.nu, p.nu), rz(nr, p.ny), r2z(nr, p.ny);
  Eigen::MatrixXcd shifted(nr, nr);
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu_w, lu_m;
  // f'/f at a point, f = det(zI - A_cl).
  const auto log_derivative = [&](Complex at) {
    Complex trace = 0.0;
    plant_at(p.terms, p.residues, at, g, dg, trace);
    k_z = l.x.cast<Complex>();
    dk.setZero();
    if (nr > 0) {
      shifted = -l.w.cast<Complex>();
      shifted.diagonal().array() += at;
      lu_w.compute(shifted);
      rz = lu_w.solve(l.z.cast<Complex>());
      r2z = lu_w.solve(rz);
      k_z.noalias() += l.y * rz;
      dk.noalias() = -(l.y * r2z);
      for (Eigen::Index j = 0; j < l.w_poles.size(); ++j) trace += 1.0 / (at - l.w_poles(j));
    }
    m = -k_z * g;
    m.diagonal().array() += 1.0;
    dm.noalias() = -(dk * g);
    dm.noalias() -= k_z * dg;
    lu_m.compute(m);
    return trace + lu_m.solve(dm).trace();
  };

  std::vector<char> done(n_cl, 0);
  int sweeps = 0;
  double largest = 0.0;
  for (; sweeps < kMaxSweeps; ++sweeps) {
    largest = 0.0;
    bool all = true;
    for (int k = 0; k < n_cl; ++k) {
      if (done[k]) continue;
      const Complex lk = log_derivative(z(k));
      Complex repulsion = 0.0;
      for (int j = 0; j < n_cl; ++j) {
        if (j == k) continue;
        // 1 / d as conj(d) / |d|^2: the library's complex division guards
        // against overflow at a cost this O(n^2) sum feels.
        const double re = z(k).real() - z(j).real(), im = z(k).imag() - z(j).imag();
        const double inverse = 1.0 / (re * re + im * im);
        repulsion += Complex(re * inverse, -im * inverse);
      }
      const Complex newton = 1.0 / lk;
      const Complex step = newton / (1.0 - newton * repulsion);
      if (!std::isfinite(step.real()) || !std::isfinite(step.imag())) {
        // On a pole of P or K, or a rounding accident: move off and retry.
        z(k) += 1e-7 * (1.0 + std::abs(z(k))) * Complex(0.6, 0.8);
        all = false;
        continue;
      }
      z(k) -= step;
      const double relative = std::abs(step) / std::max(1.0, std::abs(z(k)));
      largest = std::max(largest, relative);
      if (relative <= kConverged) {
        done[k] = 1;
      } else {
        all = false;
      }
    }
    if (all) break;
  }
  if (summary) {
    summary->sweeps = sweeps;
    summary->largest_step = largest;
  }
  if (sweeps == kMaxSweeps) return false;
  // A conjugate pair split by less than rounding is a double real root.
  for (int k = 0; k < n_cl; ++k) {
    if (std::abs(z(k).imag()) <= 1e-13 * std::max(1.0, std::abs(z(k)))) z(k).imag(0.0);
  }
  values.resize(l.size);
  values.head(n_cl) = z;
  values.tail(l.outside_values.size()) = l.outside_values;
  return true;
}

LoopPoles::Eigenvectors LoopPoles::eigenvectors(Complex z, Eigen::VectorXcd& right,
                                                Eigen::VectorXcd& left) const {
  if (!loop_) return Eigenvectors::kNone;
  const Plant& p = *plant_;
  const Loop& l = *loop_;
  right.setZero(l.size);
  left.setZero(l.size);
  for (Eigen::Index k = 0; k < l.outside_values.size(); ++k) {
    if (l.outside_values(k) != z) continue;
    for (std::size_t i = 0; i < l.outside.size(); ++i) {
      right(l.outside[i]) = l.outside_right(static_cast<Eigen::Index>(i), k);
      left(l.outside[i]) = l.outside_left(static_cast<Eigen::Index>(i), k);
    }
    return Eigenvectors::kOutside;
  }
  const Eigen::Index nr = l.w.rows();
  Eigen::MatrixXcd g(p.ny, p.nu), dg(p.ny, p.nu);
  Complex trace;
  plant_at(p.terms, p.residues, z, g, dg, trace);
  Eigen::MatrixXcd shifted_w = -l.w.cast<Complex>();
  shifted_w.diagonal().array() += z;
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu_w(shifted_w);
  Eigen::MatrixXcd k_z = l.x.cast<Complex>();
  if (nr > 0) k_z.noalias() += l.y * lu_w.solve(l.z.cast<Complex>());
  Eigen::MatrixXcd m = -k_z * g;
  m.diagonal().array() += 1.0;
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (sigma.size() == 0 || !(sigma(sigma.size() - 1) <= 1e-8 * std::max(1.0, sigma(0)))) {
    return Eigenvectors::kNone;
  }
  const Eigen::VectorXcd q = svd.matrixV().col(p.nu - 1);  // (I - K P) q = 0
  const Eigen::VectorXcd r = svd.matrixU().col(p.nu - 1);  // r^H (I - K P) = 0
  // Modal states: v_p = (zI - A)^-1 B q and w_p = (zI - A)^-H C^H K^H r,
  // block by block.
  const Eigen::VectorXcd kr = k_z.adjoint() * r;
  Eigen::VectorXcd cv = Eigen::VectorXcd::Zero(p.ny);  // C v_p = P q
  Eigen::VectorXcd bw = Eigen::VectorXcd::Zero(p.nu);  // B^H w_p
  for (const Plant::Block& block : p.blocks) {
    Eigen::MatrixXcd shifted = -block.a.cast<Complex>();
    shifted.diagonal().array() += z;
    const Eigen::VectorXcd v = shifted.partialPivLu().solve(block.b.cast<Complex>() * q);
    const Eigen::VectorXcd w =
        shifted.adjoint().partialPivLu().solve(block.c.adjoint().cast<Complex>() * kr);
    cv.noalias() += block.c.cast<Complex>() * v;
    bw.noalias() += block.b.adjoint().cast<Complex>() * w;
    for (std::size_t i = 0; i < block.at.size(); ++i) {
      right(l.modal_at[block.at[i]]) = v(static_cast<Eigen::Index>(i));
      left(l.modal_at[block.at[i]]) = w(static_cast<Eigen::Index>(i));
    }
  }
  // r: v_r = (zI - W)^-1 Z C v_p, w_r = (zI - W)^-H Y^H B^H w_p.
  if (nr > 0) {
    const Eigen::VectorXcd vr = lu_w.solve(l.z.cast<Complex>() * cv);
    const Eigen::VectorXcd wr =
        shifted_w.adjoint().partialPivLu().solve(l.y.adjoint().cast<Complex>() * bw);
    for (Eigen::Index i = 0; i < nr; ++i) {
      right(l.rest_at[i]) = vr(i);
      left(l.rest_at[i]) = wr(i);
    }
  }
  // o, fed by the loop or feeding it (never both): v_o = (zI - A_oo)^-1
  // A_os v, w_o = (zI - A_oo)^-H A_so^H w.
  if (!l.outside.empty()) {
    const Eigen::Index ns = static_cast<Eigen::Index>(l.modal_at.size() + l.rest_at.size());
    Eigen::VectorXcd v_loop(ns), w_loop(ns);
    for (Eigen::Index i = 0; i < ns; ++i) {
      const int at = i < static_cast<Eigen::Index>(l.modal_at.size())
                         ? l.modal_at[i]
                         : l.rest_at[i - static_cast<Eigen::Index>(l.modal_at.size())];
      v_loop(i) = right(at);
      w_loop(i) = left(at);
    }
    Eigen::MatrixXcd shifted = -l.a_oo.cast<Complex>();
    shifted.diagonal().array() += z;
    const Eigen::VectorXcd vo = shifted.partialPivLu().solve(l.a_os.cast<Complex>() * v_loop);
    const Eigen::VectorXcd wo =
        shifted.adjoint().partialPivLu().solve(l.a_so.transpose().cast<Complex>() * w_loop);
    for (std::size_t i = 0; i < l.outside.size(); ++i) {
      right(l.outside[i]) = vo(static_cast<Eigen::Index>(i));
      left(l.outside[i]) = wo(static_cast<Eigen::Index>(i));
    }
  }
  return right.allFinite() && left.allFinite() ? Eigenvectors::kLoop : Eigenvectors::kNone;
}

}  // namespace aerotune
