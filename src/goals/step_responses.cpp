#include "goals/step_responses.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <limits>

#include "aerotune/core/error.hpp"
#include "kernels/small_matvec.hpp"

namespace aerotune::goals_detail {

using kernels::small_matvec;

// Per union input: the reachable block of A and B (for step and
// final_value) and the factorisation of I - A on it.
struct StepResponses::Reach {
  std::vector<int> states;  // reachable from the input, ascending
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  Eigen::MatrixXd c;  // union outputs x reachable states
  // The simulated block (StepSimulation::states): A, B on it, and the
  // outputs requested with this input that it moves, with their C.
  Eigen::MatrixXd sim_a, sim_c;
  Eigen::VectorXd sim_b;
  std::vector<int> sim_rows;
  // States a gradient needs beyond what A's pattern shows (a parameter at
  // exactly 0 cuts an edge its dA still has), added this version.
  std::vector<int> extra;
  long long version = -1;
  Eigen::PartialPivLU<Eigen::MatrixXd> i_minus_a;
  long long lu_version = -1;
};

struct StepResponses::PerModel {
  std::vector<StepSimulation> steps;  // per union input
  std::vector<long long> step_version;
  std::vector<Reach> reach;
  Eigen::MatrixXd y_moved;               // step(): C x on the moved rows
  std::vector<int> candidates, sim_pos;  // state-set scratch (simulated block, adjoint)
  std::vector<char> in_reach, in_x;
  // Adjoint scratch: the co-reachable states of the current request, the
  // transposed block of A on them, positions of states in the compact
  // vectors (-1: outside), and dA's sub-block selections.
  std::vector<int> observed;
  std::vector<int> observed_pos, reached_pos;
  std::vector<char> mark;
  std::vector<int> stack, rows;
  Eigen::MatrixXd at_observed, observed_block;
  Eigen::PartialPivLU<Eigen::MatrixXd> observed_lu;
  Eigen::VectorXd mu, rhs;
  std::vector<int> sel_rows, sel_cols;  // positions in the index's rows / cols kept
  std::vector<std::vector<std::pair<int, double>>> term_entries;  // per adjoint term: (p, C)
  std::vector<int> sub_row_sel, sub_col_sel;  // index sub position -> kept position or -1
  Eigen::MatrixXd lambda_sub, x_sub, g_sub;   // scratch
};

namespace {

// <dA, G> over dA's nonzero entries, G given on the kept rows and columns
// of the index's sub-block (row_sel / col_sel map a sub-block position to
// its kept position, -1 where G is zero).
template <typename Entries>
double sparse_inner(const Entries& entries, const Eigen::MatrixXd& g_sub,
                    const std::vector<int>& row_sel, const std::vector<int>& col_sel) {
  double sum = 0.0;
  for (const auto& e : entries) {
    const int r = row_sel[e.sub_row], c = col_sel[e.sub_col];
    if (r >= 0 && c >= 0) sum += e.value * g_sub(r, c);
  }
  return sum;
}

// sum_p full(states[p]) compact(p): a row or column of a realisation matrix
// (full state length) against a vector given on a subset of the states.
template <typename Full, typename Compact>
double dot_on(const Full& full, const std::vector<int>& states, const Compact& compact) {
  double sum = 0.0;
  for (std::size_t p = 0; p < states.size(); ++p) {
    sum += full(states[p]) * compact(static_cast<Eigen::Index>(p));
  }
  return sum;
}

}  // namespace

StepResponses::StepResponses(int num_models, int num_tunables, ClosedLoopRealizations& loops,
                             const TimeRequests& requests, const long long& version,
                             GoalContextStats& stats)
    : num_tunables_(num_tunables),
      loops_(loops),
      requests_(requests),
      version_(version),
      stats_(stats),
      models_(num_models) {}

StepResponses::~StepResponses() = default;

void StepResponses::reset(int num_union_inputs) {
  for (PerModel& m : models_) {
    m.steps.assign(num_union_inputs, StepSimulation{});
    m.step_version.assign(num_union_inputs, -1);
    m.reach.assign(num_union_inputs, Reach{});
  }
}

void StepResponses::ensure_reach(int model, int input) {
  PerModel& c = models_[model];
  Reach& r = c.reach[input];
  if (r.version == version_) return;
  const StateSpace& sys = loops_.get(model, false).system;
  const StateGraph& graph = loops_.graph(model);
  const int n = sys.num_states();
  c.mark.assign(n, 0);
  for (int i = 0; i < n; ++i) c.mark[i] = sys.b()(i, input) != 0.0 ? 1 : 0;
  close_under(graph.from, c.mark, c.stack, r.states);
  r.a = sys.a()(r.states, r.states);
  r.b = sys.b()(r.states, input);
  r.c = sys.c()(Eigen::all, r.states);
  r.extra.clear();
  r.version = version_;
  select_simulated(c, sys, graph, input);
}

void StepResponses::select_simulated(PerModel& c, const StateSpace& sys, const StateGraph& graph,
                                     int input) {
  Reach& r = c.reach[input];
  const int n = sys.num_states();
  // The reachable states that an output requested with this input reads,
  // directly or through other states, closed over A's predecessors: the
  // rest move no requested output (the command filters and feedforward of
  // the other axes, the loops' states no output of this axis sees).
  c.mark.assign(n, 0);
  for (int row : requests_.rows_of(input)) {
    for (int i = 0; i < n; ++i) {
      if (sys.c()(row, i) != 0.0) c.mark[i] = 1;
    }
  }
  for (int j : r.extra) c.mark[j] = 1;
  close_under(graph.into, c.mark, c.stack, c.candidates);
  std::vector<int>& sim = c.steps[input].states;
  sim.clear();
  std::set_intersection(r.states.begin(), r.states.end(), c.candidates.begin(), c.candidates.end(),
                        std::back_inserter(sim));
  r.sim_a = sys.a()(sim, sim);
  r.sim_b = sys.b()(sim, input);
  r.sim_rows.clear();
  for (int row : requests_.rows_of(input)) {
    if ((sys.c()(row, sim).array() != 0.0).any()) r.sim_rows.push_back(row);
  }
  r.sim_c = sys.c()(r.sim_rows, sim);
  c.step_version[input] = -1;
}

// Widens the simulated block of `input` by the states that the gradient of
// output `rows` reads through dA and dC but A's pattern does not show (a
// parameter at exactly 0); observe() must have run for `rows`. Returns true
// when it widened it (the simulation must run again).
bool StepResponses::cover_gradient(PerModel& c, const ClosedLoopModel& loop,
                                   const DerivativeIndex& index, const StateGraph& graph,
                                   int input, const std::vector<int>& rows) {
  Reach& r = c.reach[input];
  const int n = loop.system.num_states();
  const std::vector<int>& sim = c.steps[input].states;
  c.sim_pos.assign(n, -1);
  for (std::size_t p = 0; p < sim.size(); ++p) c.sim_pos[sim[p]] = static_cast<int>(p);
  c.in_reach.assign(n, 0);
  for (int i : r.states) c.in_reach[i] = 1;
  bool widened = false;
  const auto need = [&](int j) {
    if (c.in_reach[j] && c.sim_pos[j] < 0) {
      r.extra.push_back(j);
      c.sim_pos[j] = n;  // asked for once
      widened = true;
    }
  };
  // dA x on the rows the adjoint covers (observe() ran for `rows`), and dC x.
  for (const auto& list : index.entries) {
    for (const auto& e : list) {
      if (c.observed_pos[e.row] >= 0) need(e.col);
    }
  }
  for (int row : rows) {
    const char* nonzero = index.dc_nonzero.data() + static_cast<std::size_t>(row) * n;
    for (int i = 0; i < n; ++i) {
      if (nonzero[i]) need(i);
    }
  }
  if (widened) select_simulated(c, loop.system, graph, input);
  return widened;
}

const StepSimulation& StepResponses::step(int model, int input) {
  PerModel& c = models_[model];
  if (input < 0 || input >= static_cast<int>(requests_.union_inputs().size())) {
    throw InputError(fmt::format("goal context: time-domain input index {} out of range", input));
  }
  if (c.step_version[input] != version_) {
    const StateSpace& sys = loops_.get(model, false).system;
    ensure_reach(model, input);
    const Reach& r = c.reach[input];
    const int ns = static_cast<int>(r.sim_b.size());
    const int steps = requests_.steps();
    StepSimulation& s = c.steps[input];
    s.x.resize(ns, steps + 1);
    s.x.col(0).setZero();
    for (int k = 0; k < steps; ++k) {
      small_matvec(r.sim_a, s.x.col(k).data(), s.x.col(k + 1).data());
      s.x.col(k + 1) += r.sim_b;
    }
    // y = C x + D u on the requested rows, C x only where the simulated
    // states move them; the rows no request pairs with this input are NaN.
    s.y.setConstant(sys.num_outputs(), steps + 1, std::numeric_limits<double>::quiet_NaN());
    for (int row : requests_.rows_of(input)) s.y.row(row).setConstant(sys.d()(row, input));
    c.y_moved.noalias() = r.sim_c * s.x;
    for (std::size_t i = 0; i < r.sim_rows.size(); ++i) {
      s.y.row(r.sim_rows[i]) += c.y_moved.row(static_cast<Eigen::Index>(i));
    }
    c.step_version[input] = version_;
    ++stats_.simulations;
  }
  return c.steps[input];
}

// The co-reachable states of output `rows`: those that reach them through A.
void StepResponses::observe(PerModel& c, const StateSpace& sys, const StateGraph& graph,
                            const std::vector<int>& rows) {
  const int n = sys.num_states();
  c.mark.assign(n, 0);
  for (int row : rows) {
    for (int i = 0; i < n; ++i) {
      if (sys.c()(row, i) != 0.0) c.mark[i] = 1;
    }
  }
  close_under(graph.into, c.mark, c.stack, c.observed);
  const int no = static_cast<int>(c.observed.size());
  c.observed_pos.assign(n, -1);
  for (int p = 0; p < no; ++p) c.observed_pos[c.observed[p]] = p;
}

// The adjoint lambda = A^T lambda' + C^T g is needed only where the gradient
// reads it: on the rows of dA's entries from a state of `x_states` (where x
// moves) and on the rows of dB's entries for the input. Lambda on a state
// depends on lambda on that state's successors alone, so those rows and
// the states they reach form a closed system, and the adjoint on its
// co-reachable states is exact there.
void StepResponses::restrict_adjoint(PerModel& c, const ClosedLoopModel& loop,
                                     const DerivativeIndex& index, const StateGraph& graph,
                                     int input, const std::vector<int>& x_states) {
  const StateSpace& sys = loop.system;
  const int n = sys.num_states();
  c.in_x.assign(n, 0);
  for (int s : x_states) c.in_x[s] = 1;
  c.mark.assign(n, 0);
  for (int j = 0; j < num_tunables_; ++j) {
    for (const auto& e : index.entries[j]) {
      if (c.in_x[e.col]) c.mark[e.row] = 1;
    }
  }
  const char* db_nonzero = index.db_nonzero.data() + static_cast<std::size_t>(input) * n;
  for (int i = 0; i < n; ++i) {
    if (db_nonzero[i]) c.mark[i] = 1;
  }
  close_under(graph.from, c.mark, c.stack, c.candidates);
  std::size_t kept = 0;
  for (int s : c.observed) {
    if (c.mark[s]) c.observed[kept++] = s;
  }
  c.observed.resize(kept);
  c.observed_pos.assign(n, -1);
  for (std::size_t p = 0; p < kept; ++p) c.observed_pos[c.observed[p]] = static_cast<int>(p);
  c.at_observed = sys.a()(c.observed, c.observed).transpose();
}

// The part of the index's sub-block an adjoint over c.observed and a
// simulation over `x_states` can touch.
void StepResponses::select_adjoint_block(PerModel& c, const DerivativeIndex& index,
                                         const std::vector<int>& x_states) {
  const int n = static_cast<int>(c.observed_pos.size());
  c.reached_pos.assign(n, -1);
  for (std::size_t p = 0; p < x_states.size(); ++p) c.reached_pos[x_states[p]] = static_cast<int>(p);
  c.sel_rows.clear();
  c.sel_cols.clear();
  c.sub_row_sel.assign(index.rows.size(), -1);
  c.sub_col_sel.assign(index.cols.size(), -1);
  for (std::size_t i = 0; i < index.rows.size(); ++i) {
    if (c.observed_pos[index.rows[i]] >= 0) {
      c.sub_row_sel[i] = static_cast<int>(c.sel_rows.size());
      c.sel_rows.push_back(static_cast<int>(i));
    }
  }
  for (std::size_t i = 0; i < index.cols.size(); ++i) {
    if (c.reached_pos[index.cols[i]] >= 0) {
      c.sub_col_sel[i] = static_cast<int>(c.sel_cols.size());
      c.sel_cols.push_back(static_cast<int>(i));
    }
  }
}

void StepResponses::functional_gradient(int model, int input,
                                        const std::vector<OutputWeights>& terms,
                                        Eigen::Ref<Eigen::VectorXd> gradient) {
  const ClosedLoopModel& loop = loops_.get(model, true);
  const StepSimulation& sim = step(model, input);
  const StateSpace& sys = loop.system;
  const int n = sys.num_states();
  const int steps = requests_.steps();
  gradient.setZero();
  if (n == 0) {
    // Static loop: only D matters.
    for (const auto& t : terms) {
      const double sum = t.weights.sum();
      for (int j = 0; j < num_tunables_; ++j) {
        gradient(j) += loop.derivatives.derivatives[j].dd(t.row, input) * sum;
      }
    }
    return;
  }
  ++stats_.adjoint_passes;
  PerModel& c = models_[model];
  const DerivativeIndex& index = loops_.index(model);
  const StateGraph& graph = loops_.graph(model);
  c.rows.clear();
  for (const auto& t : terms) c.rows.push_back(t.row);
  observe(c, sys, graph, c.rows);
  if (cover_gradient(c, loop, index, graph, input, c.rows)) step(model, input);
  restrict_adjoint(c, loop, index, graph, input, sim.states);
  select_adjoint_block(c, index, sim.states);
  const int no = static_cast<int>(c.observed.size());
  // lambda_k = A^T lambda_{k+1} + C^T g_k, k = steps..0, lambda_{steps+1} = 0,
  // on the co-reachable states (lambda is zero elsewhere).
  lambda_.resize(no, steps + 2);
  lambda_.col(steps + 1).setZero();
  vec_b_.resize(no);
  // Each term's output row on the co-reachable states, its nonzeros only
  // (an output is one or two states: an angle, a filter's reference).
  c.term_entries.resize(terms.size());
  for (std::size_t q = 0; q < terms.size(); ++q) {
    c.term_entries[q].clear();
    for (int p = 0; p < no; ++p) {
      const double v = sys.c()(terms[q].row, c.observed[p]);
      if (v != 0.0) c.term_entries[q].emplace_back(p, v);
    }
  }
  for (int k = steps; k >= 0; --k) {
    double* lambda_k = lambda_.col(k).data();
    small_matvec(c.at_observed, lambda_.col(k + 1).data(), lambda_k);
    for (std::size_t q = 0; q < terms.size(); ++q) {
      const OutputWeights& t = terms[q];
      if (k < t.weights.size() && t.weights(k) != 0.0) {
        for (const auto& [p, v] : c.term_entries[q]) lambda_k[p] += t.weights(k) * v;
      }
    }
  }
  // dJ = sum_k lambda_{k+1}^T (dA x_k + dB u) + sum_k g_k^T (dC x_k + dD u),
  // the dA term from G = sum_k lambda_{k+1} x_k^T on the part of dA's
  // sub-block where lambda (rows) and x (columns) can be nonzero.
  const int nr = static_cast<int>(c.sel_rows.size()), nc = static_cast<int>(c.sel_cols.size());
  c.lambda_sub.resize(nr, steps);
  for (int i = 0; i < nr; ++i) {
    c.lambda_sub.row(i) = lambda_.row(c.observed_pos[index.rows[c.sel_rows[i]]]).segment(1, steps);
  }
  c.x_sub.resize(nc, steps);
  for (int i = 0; i < nc; ++i) {
    c.x_sub.row(i) = sim.x.row(c.reached_pos[index.cols[c.sel_cols[i]]]).head(steps);
  }
  c.g_sub.noalias() = c.lambda_sub * c.x_sub.transpose();
  vec_a_ = lambda_.middleCols(1, steps).rowwise().sum();
  for (int j = 0; j < num_tunables_; ++j) {
    const RealizationDerivative& d = loop.derivatives.derivatives[j];
    gradient(j) = sparse_inner(index.entries[j], c.g_sub, c.sub_row_sel, c.sub_col_sel) +
                  dot_on(d.db.col(input), c.observed, vec_a_);
  }
  for (const auto& t : terms) {
    const int len = static_cast<int>(std::min<Eigen::Index>(t.weights.size(), steps + 1));
    vec_b_.noalias() = sim.x.leftCols(len) * t.weights.head(len);
    const double sum = t.weights.head(len).sum();
    for (int j = 0; j < num_tunables_; ++j) {
      const RealizationDerivative& d = loop.derivatives.derivatives[j];
      gradient(j) += dot_on(d.dc.row(t.row), sim.states, vec_b_) + d.dd(t.row, input) * sum;
    }
  }
}

void StepResponses::sample_gradients(int model, int input, int row,
                                     const std::vector<int>& samples,
                                     Eigen::MatrixXd& gradients) {
  const ClosedLoopModel& loop = loops_.get(model, true);
  const StepSimulation& sim = step(model, input);
  const StateSpace& sys = loop.system;
  const int n = sys.num_states();
  const int np = num_tunables_;
  const int steps = requests_.steps();
  gradients.setZero(np, static_cast<Eigen::Index>(samples.size()));
  int kmax = 0;
  for (int k : samples) {
    if (k < 0 || k > steps) {
      throw InputError(fmt::format("goal context: sample {} outside 0..{}", k, steps));
    }
    kmax = std::max(kmax, k);
  }
  ++stats_.adjoint_passes;
  PerModel& c = models_[model];
  const DerivativeIndex& index = loops_.index(model);
  const StateGraph& graph = loops_.graph(model);
  c.rows.assign(1, row);
  observe(c, sys, graph, c.rows);
  if (cover_gradient(c, loop, index, graph, input, c.rows)) step(model, input);
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const int k = samples[s];
    for (int j = 0; j < np; ++j) {
      const RealizationDerivative& d = loop.derivatives.derivatives[j];
      gradients(j, s) = d.dd(row, input) + dot_on(d.dc.row(row), sim.states, sim.x.col(k));
    }
  }
  if (n == 0 || kmax == 0) return;
  // mu_i = (A^T)^i c^T on the states that reach the output (observe()
  // above): the adjoint of one output sample, shared by every sample of
  // that output (y_k depends on x_j through mu_{k-1-j}).
  restrict_adjoint(c, loop, index, graph, input, sim.states);
  select_adjoint_block(c, index, sim.states);
  const int no = static_cast<int>(c.observed.size());
  lambda_.resize(no, kmax);
  for (int p = 0; p < no; ++p) lambda_(p, 0) = sys.c()(row, c.observed[p]);
  for (int i = 1; i < kmax; ++i) {
    small_matvec(c.at_observed, lambda_.col(i - 1).data(), lambda_.col(i).data());
  }
  const int nr = static_cast<int>(c.sel_rows.size()), nc = static_cast<int>(c.sel_cols.size());
  c.lambda_sub.resize(nr, kmax);
  for (int i = 0; i < nr; ++i) {
    c.lambda_sub.row(i) = lambda_.row(c.observed_pos[index.rows[c.sel_rows[i]]]).head(kmax);
  }
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const int k = samples[s];
    if (k == 0) continue;
    // G = sum_{i<k} mu_i x_{k-1-i}^T, on the kept part of dA's sub-block.
    c.x_sub.resize(nc, k);
    for (int i = 0; i < k; ++i) {
      for (int q = 0; q < nc; ++q) {
        c.x_sub(q, i) = sim.x(c.reached_pos[index.cols[c.sel_cols[q]]], k - 1 - i);
      }
    }
    c.g_sub.noalias() = c.lambda_sub.leftCols(k) * c.x_sub.transpose();
    vec_a_ = lambda_.leftCols(k).rowwise().sum();
    for (int j = 0; j < np; ++j) {
      const RealizationDerivative& d = loop.derivatives.derivatives[j];
      gradients(j, s) += sparse_inner(index.entries[j], c.g_sub, c.sub_row_sel, c.sub_col_sel) +
                         dot_on(d.db.col(input), c.observed, vec_a_);
    }
  }
}

bool StepResponses::final_value(int model, int input, int row, bool stable, double& value,
                                Eigen::VectorXd* gradient) {
  const ClosedLoopModel& loop = loops_.get(model, gradient != nullptr);
  PerModel& c = models_[model];
  if (input < 0 || input >= static_cast<int>(requests_.union_inputs().size())) {
    throw InputError(fmt::format("goal context: time-domain input index {} out of range", input));
  }
  if (gradient != nullptr) gradient->setZero(num_tunables_);
  if (!stable) return false;
  const StateSpace& sys = loop.system;
  const int n = sys.num_states();
  if (n == 0) {
    value = sys.d()(row, input);
    if (gradient != nullptr) {
      for (int j = 0; j < num_tunables_; ++j) {
        (*gradient)(j) = loop.derivatives.derivatives[j].dd(row, input);
      }
    }
    return true;
  }
  // x_ss = (I - A)^-1 b is zero outside the reachable states; on them it
  // solves the reachable block.
  ensure_reach(model, input);
  Reach& r = c.reach[input];
  const std::vector<int>& states = r.states;
  const int nx = static_cast<int>(states.size());
  if (r.lu_version != version_) {
    r.i_minus_a.compute(Eigen::MatrixXd::Identity(nx, nx) - r.a);
    r.lu_version = version_;
  }
  if (nx > 0 && !(r.i_minus_a.rcond() > 1e-13)) return false;
  if (nx > 0) {
    vec_b_ = r.i_minus_a.solve(r.b);  // x_ss
  } else {
    vec_b_.resize(0);
  }
  value = sys.d()(row, input) + (nx > 0 ? r.c.row(row).dot(vec_b_) : 0.0);
  if (gradient != nullptr) {
    // mu = (I - A)^-T c^T, zero outside the states that reach the output.
    const DerivativeIndex& index = loops_.index(model);
    const StateGraph& graph = loops_.graph(model);
    c.rows.assign(1, row);
    observe(c, sys, graph, c.rows);
    restrict_adjoint(c, loop, index, graph, input, states);
    select_adjoint_block(c, index, states);
    const int no = static_cast<int>(c.observed.size());
    Eigen::VectorXd& mu = c.mu;
    mu.setZero(no);
    if (no > 0) {
      c.rhs.resize(no);
      for (int p = 0; p < no; ++p) c.rhs(p) = sys.c()(row, c.observed[p]);
      c.observed_block = -c.at_observed;  // (I - A)^T on the co-reachable block
      c.observed_block.diagonal().array() += 1.0;
      c.observed_lu.compute(c.observed_block);
      mu = c.observed_lu.solve(c.rhs);
    }
    for (int j = 0; j < num_tunables_; ++j) {
      const RealizationDerivative& d = loop.derivatives.derivatives[j];
      double mu_da_x = 0.0;  // mu^T dA x_ss over dA's nonzero entries
      for (const auto& e : index.entries[j]) {
        const int p = c.observed_pos[e.row], q = c.reached_pos[e.col];
        if (p >= 0 && q >= 0) mu_da_x += e.value * mu(p) * vec_b_(q);
      }
      (*gradient)(j) = dot_on(d.dc.row(row), states, vec_b_) + d.dd(row, input) + mu_da_x +
                       dot_on(d.db.col(input), c.observed, mu);
    }
  }
  return true;
}

}  // namespace aerotune::goals_detail
