#include "goals/closed_loop_poles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/hessenberg_lu.hpp"
#include "aerotune/lti/loop_poles.hpp"

namespace aerotune::goals_detail {

namespace {

// Whether every dA entry between two states of different `label`s lies on
// an edge of A's pattern (a parameter at exactly 0 can remove one).
bool entries_between_on_pattern(const DerivativeIndex& index, const Eigen::MatrixXd& a,
                                const std::vector<int>& label) {
  for (const auto& list : index.entries) {
    for (const auto& entry : list) {
      if (label[entry.row] != label[entry.col] && a(entry.row, entry.col) == 0.0) return false;
    }
  }
  return true;
}

}  // namespace

struct ClosedLoopPoles::PerModel {
  ClosedLoopEigen eigen;
  long long version = -1;
  bool stable = false;
  // Around a large plant: the poles from the loop's small determinant,
  // when `structured` holds at this version (else the dense path below).
  std::unique_ptr<LoopPoles> loop_poles;
  bool structured = false;
  std::vector<int> outside_mark;  // 1 for the states outside the loop, at block_check_version
  // The strongly connected components of A's pattern at `version`: their
  // states (ascending), each state's component, each eigenvalue's.
  std::vector<std::vector<int>> components;
  std::vector<int> component_of, eigen_component;
  std::vector<char> assigned, mark;
  std::vector<int> stack, reach_fwd, reach_bwd, component;
  Eigen::MatrixXd block;
  Eigen::EigenSolver<Eigen::MatrixXd> eigen_solver;
  // Per component: its block of A reduced once per version to Hessenberg
  // form, for eigenvalue derivatives on the block alone.
  struct BlockHessenberg {
    Eigen::HessenbergDecomposition<Eigen::MatrixXd> decomposition;
    Eigen::MatrixXd a, h, q;
    long long version = -1;
  };
  std::vector<BlockHessenberg> block_hessenberg;
  // Whether every dA entry between two components lies on an edge of A's
  // pattern (then an eigenvalue's derivative involves its own block only),
  // at block_check_version.
  bool blocks_hold = false;
  long long block_check_version = -1;
  // The whole A = Q H Q^T once per version (H upper Hessenberg): inverse
  // iteration on H - shift I then costs O(n^2) per eigenvalue.
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hessenberg;
  Eigen::MatrixXd h, q;
  long long hessenberg_version = -1;
  HessenbergLu shifted_lu;
  Eigen::VectorXcd v, w;
  Eigen::VectorXd vr, vi;
  std::vector<int> block_pos;
};

ClosedLoopPoles::ClosedLoopPoles(const Architecture& architecture, int num_tunables,
                                 ClosedLoopRealizations& loops, const long long& version,
                                 bool structured)
    : architecture_(architecture),
      num_tunables_(num_tunables),
      loops_(loops),
      version_(version),
      models_(architecture.num_models()) {
  for (int m = 0; structured && m < architecture.num_models(); ++m) {
    const StateSpace& plant = architecture.plant(m).realization();
    if (plant.num_states() < LoopPoles::kWorthwhileStates) continue;
    auto loop = std::make_unique<LoopPoles>(plant);
    if (loop->worthwhile()) models_[m].loop_poles = std::move(loop);
  }
}

ClosedLoopPoles::~ClosedLoopPoles() = default;

void ClosedLoopPoles::reset() {
  for (PerModel& m : models_) {
    m.version = -1;
    m.block_check_version = -1;
    m.hessenberg_version = -1;
    for (auto& bh : m.block_hessenberg) bh.version = -1;
  }
}

const ClosedLoopEigen& ClosedLoopPoles::eigen(int model) {
  PerModel& c = models_[model];
  if (c.version == version_) return c.eigen;
  const StateSpace& sys = loops_.get(model, false).system;
  const int n = sys.num_states();
  const int plant_states = architecture_.plant(model).num_states();
  // Started from the open-loop poles every time, not from the last
  // evaluation's: which evaluation came last depends on the thread count.
  c.structured = c.loop_poles && c.loop_poles->set_loop(sys.a(), n - plant_states) &&
                 c.loop_poles->eigenvalues(c.eigen.values);
  if (!c.structured) c.eigen.values.resize(n);
  if (n > 0 && !c.structured) {
    const StateGraph& graph = loops_.graph(model);
    const auto& a = sys.a();
    c.assigned.assign(n, 0);
    c.components.clear();
    c.component_of.assign(n, -1);
    c.eigen_component.assign(n, -1);
    int next = 0;
    for (int i = 0; i < n; ++i) {
      if (c.assigned[i]) continue;
      c.mark.assign(n, 0);
      c.mark[i] = 1;
      close_under(graph.from, c.mark, c.stack, c.reach_fwd);
      c.mark.assign(n, 0);
      c.mark[i] = 1;
      close_under(graph.into, c.mark, c.stack, c.reach_bwd);
      c.component.clear();  // forward and backward reachable: i's component
      std::set_intersection(c.reach_fwd.begin(), c.reach_fwd.end(), c.reach_bwd.begin(),
                            c.reach_bwd.end(), std::back_inserter(c.component));
      const int id = static_cast<int>(c.components.size());
      c.components.push_back(c.component);
      for (int j : c.component) {
        c.assigned[j] = 1;
        c.component_of[j] = id;
      }
      const int k = static_cast<int>(c.component.size());
      for (int e = 0; e < k; ++e) c.eigen_component[next + e] = id;
      if (k == 1) {
        c.eigen.values(next++) = a(i, i);
        continue;
      }
      c.block = a(c.component, c.component);
      c.eigen_solver.compute(c.block, false);
      if (c.eigen_solver.info() != Eigen::Success) {
        throw NumericalError(fmt::format("closed-loop eigenvalues of model '{}' did not converge",
                                         architecture_.model_name(model)));
      }
      c.eigen.values.segment(next, k) = c.eigen_solver.eigenvalues();
      next += k;
    }
  }
  c.stable = c.eigen.values.size() == 0 || c.eigen.values.cwiseAbs().maxCoeff() < 1.0;
  c.version = version_;
  return c.eigen;
}

bool ClosedLoopPoles::stable(int model) {
  eigen(model);
  return models_[model].stable;
}

bool ClosedLoopPoles::derivative(int model, int index, Eigen::VectorXcd& dz) {
  const ClosedLoopEigen& e = eigen(model);
  const ClosedLoopModel& loop = loops_.get(model, true);
  const DerivativeIndex& dindex = loops_.index(model);
  PerModel& c = models_[model];
  const int n = loop.system.num_states();
  const auto& a = loop.system.a();
  dz.setZero(num_tunables_);
  const std::complex<double> z = e.values(index);
  if (c.structured) {
    // w^H dA v / (w^H v) with the eigenvectors from the small determinant;
    // for a pole of the block outside the loop, its block's eigenvectors,
    // which need every dA entry between that block and the loop on A's
    // pattern (else the whole A, below).
    const LoopPoles::Eigenvectors kind = c.loop_poles->eigenvectors(z, c.v, c.w);
    if (kind == LoopPoles::Eigenvectors::kNone) return false;
    bool exact = true;
    if (kind == LoopPoles::Eigenvectors::kOutside) {
      if (c.block_check_version != version_) {
        c.outside_mark.assign(n, 0);
        for (int i : c.loop_poles->outside_states()) c.outside_mark[i] = 1;
        c.blocks_hold = entries_between_on_pattern(dindex, a, c.outside_mark);
        c.block_check_version = version_;
      }
      exact = c.blocks_hold;
    }
    if (exact) {
      const std::complex<double> wv = c.w.dot(c.v);
      if (!std::isfinite(std::abs(wv)) || std::abs(wv) < 1e-8 * c.w.norm() * c.v.norm()) return false;
      for (int j = 0; j < num_tunables_; ++j) {
        std::complex<double> sum = 0.0;
        for (const auto& entry : dindex.entries[j]) {
          sum += entry.value * std::conj(c.w(entry.row)) * c.v(entry.col);
        }
        dz(j) = sum / wv;
      }
      return true;
    }
  }
  // An eigenvalue of a component's diagonal block of the block triangular A
  // depends on that block alone while every dA entry between components
  // lies on an edge of A (a parameter at exactly 0 can remove one): its
  // right eigenvector is zero upstream of the block, its left one
  // downstream, and w^H dA v needs both only on the block. Else the whole A.
  if (!c.structured && c.block_check_version != version_) {
    c.blocks_hold = entries_between_on_pattern(dindex, a, c.component_of);
    c.block_check_version = version_;
  }
  const bool on_blocks = !c.structured && c.blocks_hold;
  const Eigen::MatrixXd* h = &c.h;
  const Eigen::MatrixXd* q = &c.q;
  const std::vector<int>* states = nullptr;  // all of them
  double scale = 1.0;
  if (on_blocks) {
    const int id = c.eigen_component[index];
    states = &c.components[id];
    const int k = static_cast<int>(states->size());
    if (k == 1) {  // v = w = e_i: dz = dA(i, i)
      const int i = (*states)[0];
      for (int j = 0; j < num_tunables_; ++j) {
        for (const auto& entry : dindex.entries[j]) {
          if (entry.row == i && entry.col == i) dz(j) += entry.value;
        }
      }
      return true;
    }
    if (c.block_hessenberg.size() < c.components.size()) {
      c.block_hessenberg.resize(c.components.size());
    }
    PerModel::BlockHessenberg& bh = c.block_hessenberg[id];
    if (bh.version != version_) {
      bh.a = a(*states, *states);
      bh.decomposition.compute(bh.a);
      bh.h = bh.decomposition.matrixH();
      bh.q = bh.decomposition.matrixQ();
      bh.version = version_;
    }
    h = &bh.h;
    q = &bh.q;
    scale = std::max(1.0, bh.a.cwiseAbs().maxCoeff());
  } else {
    if (c.hessenberg_version != version_) {
      c.hessenberg.compute(a);
      c.h = c.hessenberg.matrixH();
      c.q = c.hessenberg.matrixQ();
      c.hessenberg_version = version_;
    }
    scale = std::max(1.0, a.cwiseAbs().maxCoeff());
  }
  // Inverse iteration with a shift just off the eigenvalue (an exact shift
  // makes the factorisation singular); two sweeps converge for a simple one.
  const std::complex<double> shift = z + std::complex<double>(1e-10 * scale, 1e-10 * scale);
  // With A = Q H Q^T, H's right and left eigenvectors are Q^T v and Q^T w.
  const Eigen::Index size = h->rows();
  c.shifted_lu.compute(*h, shift);
  c.v.setOnes(size);
  c.w.setOnes(size);
  for (int it = 0; it < 3; ++it) {
    c.shifted_lu.solve_in_place(c.v);
    c.v /= c.v.norm();
    c.shifted_lu.solve_adjoint_in_place(c.w);
    c.w /= c.w.norm();
  }
  const auto back_to_a = [&c, q](Eigen::VectorXcd& u) {  // u := Q u, Q real
    c.vr.noalias() = *q * u.real();
    c.vi.noalias() = *q * u.imag();
    u.real() = c.vr;
    u.imag() = c.vi;
  };
  back_to_a(c.v);
  back_to_a(c.w);
  const std::complex<double> wv = c.w.dot(c.v);  // w^H v
  if (!std::isfinite(std::abs(wv)) || std::abs(wv) < 1e-8) return false;
  // Each state's position in v and w (-1: outside the block).
  c.block_pos.assign(n, -1);
  for (Eigen::Index p = 0; p < size; ++p) {
    c.block_pos[states ? (*states)[p] : p] = static_cast<int>(p);
  }
  // w^H A' v over the nonzero entries of the real A'.
  for (int j = 0; j < num_tunables_; ++j) {
    double re = 0.0, im = 0.0;
    for (const auto& entry : dindex.entries[j]) {
      const int pr = c.block_pos[entry.row], pc = c.block_pos[entry.col];
      if (pr < 0 || pc < 0) continue;
      const std::complex<double> wr = c.w(pr), vc = c.v(pc);
      re += entry.value * (wr.real() * vc.real() + wr.imag() * vc.imag());
      im += entry.value * (wr.real() * vc.imag() - wr.imag() * vc.real());
    }
    dz(j) = std::complex<double>(re, im) / wv;
  }
  return true;
}

}  // namespace aerotune::goals_detail
