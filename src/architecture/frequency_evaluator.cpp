#include "aerotune/architecture/frequency_evaluator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/error.hpp"
#include "aerotune/lti/complex_arithmetic.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "architecture/closure_lu.hpp"
#include "lti/instruction_sets.hpp"

namespace aerotune {

using cd = std::complex<double>;
// A signal's coefficients over the sources [v; y] are one row: row-major so
// that the row operations of the sweep run over contiguous memory.
using RowMatrix = Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

using closure_lu::lu_factor;
using closure_lu::lu_solve;

// Row i of M = I - U_y P (column-major, leading dimension nu): the row's
// y columns [y0, y1) of r against the rows of P (pp[t + j ny] = P(t, j)).
// Each entry sums over the columns in the pattern's order. With the size a
// compile-time constant (N > 0) the y columns go outer, so that one
// coefficient meets the whole row of P with the sums held in registers;
// otherwise entry by entry. The same sums either way.
template <int N>
void closure_row(const cd* r, const int* y0, const int* y1, const cd* pp, int nv, int ny, int i,
                 cd* mm, int size = N) {
  if constexpr (N > 0) {
    cd sum[N];
    for (int j = 0; j < N; ++j) sum[j] = i == j ? cd(1.0) : cd(0.0);
    for (const int* c = y0; c != y1; ++c) {
      const cd rc = r[*c];
      const cd* pt = pp + (*c - nv);
      for (int j = 0; j < N; ++j) {
        sum[j] -= complex_mul(rc, pt[static_cast<std::ptrdiff_t>(j) * ny]);
      }
    }
    for (int j = 0; j < N; ++j) mm[i + j * N] = sum[j];
  } else {
    for (int j = 0; j < size; ++j) {
      const cd* pj = pp + static_cast<std::ptrdiff_t>(j) * ny;
      cd sum = i == j ? cd(1.0) : cd(0.0);
      for (const int* c = y0; c != y1; ++c) sum -= complex_mul(r[*c], pj[*c - nv]);
      mm[i + j * size] = sum;
    }
  }
}

class SmallLu {
 public:
  // The n x n matrix to factor, written in place by the caller (column-major).
  cd* matrix(Eigen::Index n) {
    if (lu_.rows() != n) {
      lu_.resize(n, n);
      perm_.resize(static_cast<std::size_t>(n));
      inverse_diagonal_.resize(n);
    }
    return lu_.data();
  }
  // Factors matrix() in place.
  void factor() {
    const Eigen::Index n = lu_.rows();
    cd* a = lu_.data();
    switch (n) {
      case 1: lu_factor<1>(a, n, perm_.data(), inverse_diagonal_.data()); break;
      case 2: lu_factor<2>(a, n, perm_.data(), inverse_diagonal_.data()); break;
      case 3: lu_factor<3>(a, n, perm_.data(), inverse_diagonal_.data()); break;
      case 4: lu_factor<4>(a, n, perm_.data(), inverse_diagonal_.data()); break;
      default: lu_factor<0>(a, n, perm_.data(), inverse_diagonal_.data()); break;
    }
  }
  // Columns `cols[0..ncols)` of x = M^-1 rhs (x sized n x rhs.cols() once;
  // the other columns are left as they were).
  void solve_columns(const Eigen::MatrixXcd& rhs, const int* cols, int ncols,
                     Eigen::MatrixXcd& x) const {
    const Eigen::Index n = lu_.rows();
    if (x.rows() != n || x.cols() != rhs.cols()) x.resize(n, rhs.cols());
    if (n == 4) {  // two columns per AVX register where the processor has it
      closure_lu::solve4_columns(lu_.data(), perm_.data(), inverse_diagonal_.data(), rhs.data(),
                                 rhs.outerStride(), cols, ncols, x.data(), x.outerStride());
      return;
    }
    for (int q = 0; q < ncols; ++q) solve_column(rhs.col(cols[q]).data(), x.col(cols[q]).data());
  }
  // x = M^-1 rhs for every column.
  void solve(const Eigen::MatrixXcd& rhs, Eigen::MatrixXcd& x) const {
    const Eigen::Index n = lu_.rows();
    if (x.rows() != n || x.cols() != rhs.cols()) x.resize(n, rhs.cols());
    for (Eigen::Index c = 0; c < rhs.cols(); ++c) solve_column(rhs.col(c).data(), x.col(c).data());
  }

 private:
  void solve_column(const cd* b, cd* x) const {
    const Eigen::Index n = lu_.rows();
    const cd* a = lu_.data();
    const int* p = perm_.data();
    const cd* d = inverse_diagonal_.data();
    switch (n) {
      case 1: lu_solve<1>(a, n, p, d, b, x); break;
      case 2: lu_solve<2>(a, n, p, d, b, x); break;
      case 3: lu_solve<3>(a, n, p, d, b, x); break;
      case 4: lu_solve<4>(a, n, p, d, b, x); break;
      default: lu_solve<0>(a, n, p, d, b, x); break;
    }
  }

  Eigen::MatrixXcd lu_;
  Eigen::VectorXcd inverse_diagonal_;
  std::vector<int> perm_;
};

}  // namespace

struct ClosedLoopFrequencyResponse::Impl {
  const Architecture* arch = nullptr;
  int ns = 0, nv = 0, ny = 0, nu = 0, nm = 0, width = 0;
  std::vector<int> injection;  // source column injected at each signal, -1 none
  std::vector<int> measured;
  // The controller program: one step per used controller output port, in
  // frequency order, with its input signals flattened. A block-driven input
  // some step reads before the step that writes it (possible only through a
  // structurally zero dependence) reads zero: it is left out of the list.
  struct Step {
    int block = 0, port = 0, signal = 0;
    int first_input = 0, num_inputs = 0;  // into input_signal / input_port
  };
  std::vector<Step> steps;
  std::vector<int> input_signal, input_port;  // per step input: its signal, its block input
  std::vector<int> active_blocks;  // blocks with a used output (their response is needed)
  // Structural pattern: the columns of [v; y] a signal's row can be nonzero
  // in, sorted: cols[col_begin[s] .. col_begin[s + 1]), the y columns from
  // col_y[s]. Each axis of a cascaded loop sees a few sources only, so the
  // row operations run over a few columns instead of the full width. The
  // other entries of rows and drows stay exactly zero; skipping them skips
  // only additions of zero, so the values are those of the dense sweep.
  std::vector<int> col_begin, col_y, cols;
  // Per block: the steps whose rows depend on that block's parameters.
  std::vector<std::vector<int>> affected;
  const std::vector<int>* dirty = nullptr;  // steps the last derivative pass wrote
  std::vector<char> dhot;                   // signal's drows row written by the last pass
  // (*plant_grid)[m][k]: plant response (plant_outputs x plant_inputs) at
  // grid point k. Immutable once made, so evaluators on the same
  // architecture and grid share it (see the plant_source constructor).
  std::shared_ptr<const std::vector<std::vector<Eigen::MatrixXcd>>> plant_grid;
  // Per model: the plant restricted to the diagram's plant channels (so an
  // off-grid point solves only for the inputs the loop uses).
  std::vector<FrequencyResponseEvaluator> plant_eval;
  // Off-grid plant responses, per model, for the last few frequencies:
  // the derivatives at a refined peak follow the value there, and the plant
  // is fixed, so they need no second plant solve.
  struct PlantAt {
    double w = -1.0;
    std::vector<Eigen::MatrixXcd> p;
  };
  static constexpr int kPlantMemo = 16;
  std::vector<PlantAt> plant_memo;
  int plant_memo_next = 0;
  const std::vector<Eigen::MatrixXcd>* plant_at = nullptr;  // the last evaluate_at's
  void plant_at_w(double w);

  // Scratch. rows/drows hold every signal's coefficients and their
  // derivative; rows outside the steps are constant (set at construction),
  // and drows outside the last pass's steps are zero.
  RowMatrix rows, drows;
  std::vector<Eigen::MatrixXcd> g;         // per block response at the current z ...
  std::vector<const Eigen::MatrixXcd*> gp;  // ... or its cached one on the grid: read this
  // Block responses on the grid, kept while the block's revision holds: most
  // controller blocks (filters, notches, sums, saturations) are fixed during
  // a tune. A block whose response has changed more than kMaxChanges times
  // is a tuned one and is no longer cached.
  struct GridBlockCache {
    std::uint64_t revision = 0;  // of the responses held (0: none)
    int changes = 0;
    std::vector<Eigen::MatrixXcd> g;  // per grid point
    std::vector<char> have;
  };
  static constexpr int kMaxChanges = 2;
  std::vector<GridBlockCache> grid_cache;
  std::size_t grid_size = 0;
  void block_responses(cd z, int k);
  // Block b's response at grid point k from its cache (computed there on
  // first use), or null when b is not cached (a tuned block).
  const Eigen::MatrixXcd* cached_response(int b, cd z, int k);
  Eigen::MatrixXcd dg;
  Eigen::MatrixXcd u_rows, dx, dy, tmp;
  // Whether the requested outputs see the plant at all (some measured row
  // has a y column): if not, every output is R_mv and no closure is needed.
  bool outputs_see_plant = false;
  // The rows of Y = P X the closure and its derivative read: the y columns
  // of the plant-input and measured rows; and those of the measured rows.
  std::vector<int> y_used, y_measured;
  // Per-model closure state, kept for the derivative passes.
  std::vector<SmallLu> lu;
  std::vector<Eigen::MatrixXcd> x_mat, y_mat;

  cd* row(int s) { return rows.data() + static_cast<std::ptrdiff_t>(s) * width; }
  cd* drow(int s) { return drows.data() + static_cast<std::ptrdiff_t>(s) * width; }
  const int* cols_of(int s) const { return cols.data() + col_begin[s]; }
  const int* cols_end(int s) const { return cols.data() + col_begin[s + 1]; }
  const int* ycols_of(int s) const { return cols.data() + col_y[s]; }

  void compile();
  void controller_pass(cd z, int k);  // k: grid index, or -1 off the grid
  void derivative_pass(cd z, int param);
  void factor(int m, const Eigen::MatrixXcd& p, const int* x_cols, int num_x_cols);
  void close(int m, const Eigen::MatrixXcd& p, Eigen::MatrixXcd& out);
  void close_derivative(int m, const Eigen::MatrixXcd& p, Eigen::MatrixXcd& dout);
  cd paired_dot(const cd* r, int s, const Eigen::MatrixXcd& a, int c) const;
  void close_entries(int m, const Eigen::MatrixXcd& p,
                     const std::vector<std::pair<int, int>>& entries, Eigen::MatrixXcd& out);

  // For close_entries: the plant input (index into plant_input_signals) each
  // measured signal is, or -1; and per measured signal R_my P (1 x nu).
  std::vector<int> measured_input;
  Eigen::MatrixXcd w_rows;
  std::vector<long long> w_stamp;  // close_entries call that last filled a row of w_rows
  long long entries_calls = 0;
  // The columns of X the current evaluate_entries request reads (capacity nv).
  std::vector<int> entry_x_cols;
  std::vector<long long> x_col_stamp;
  std::vector<int> all_x_cols;  // 0 .. nv-1
};

void ClosedLoopFrequencyResponse::Impl::compile() {
  const int nb = static_cast<int>(arch->diagram().blocks.size());
  std::vector<bool> block_driven(ns, false), active(nb, false);
  for (const auto& port : arch->frequency_order()) {
    const int s = arch->block_output_signals(port.block)[port.port];
    if (s >= 0) block_driven[s] = true;
  }
  // Structural patterns, in step order (a stale input contributes nothing).
  std::vector<std::vector<bool>> pattern(ns, std::vector<bool>(width, false));
  for (int s = 0; s < ns; ++s) {
    if (arch->is_exogenous(s) && injection[s] >= 0) pattern[s][injection[s]] = true;
  }
  const auto& y_sig = arch->plant_output_signals();
  for (int j = 0; j < ny; ++j) {
    pattern[y_sig[j]][nv + j] = true;
    if (injection[y_sig[j]] >= 0) pattern[y_sig[j]][injection[y_sig[j]]] = true;
  }
  std::vector<bool> written(ns, false);
  for (const auto& port : arch->frequency_order()) {
    const int s = arch->block_output_signals(port.block)[port.port];
    if (s < 0) continue;
    Step st;
    st.block = port.block;
    st.port = port.port;
    st.signal = s;
    st.first_input = static_cast<int>(input_signal.size());
    const auto& ins = arch->block_input_signals(port.block);
    for (std::size_t i = 0; i < ins.size(); ++i) {
      const int in = ins[i];
      if (block_driven[in] && !written[in]) continue;  // stale: reads zero
      input_signal.push_back(in);
      input_port.push_back(static_cast<int>(i));
      for (int c = 0; c < width; ++c) {
        if (pattern[in][c]) pattern[s][c] = true;
      }
    }
    if (injection[s] >= 0) pattern[s][injection[s]] = true;
    st.num_inputs = static_cast<int>(input_signal.size()) - st.first_input;
    written[s] = true;
    // A signal no source reaches (a command filter's output, when only the
    // analysis points are injected) stays zero: its step and, if it has no
    // other, its block's response are not needed.
    if (std::find(pattern[s].begin(), pattern[s].end(), true) == pattern[s].end()) continue;
    steps.push_back(st);
    active[port.block] = true;
  }
  for (int b = 0; b < nb; ++b) {
    if (active[b]) active_blocks.push_back(b);
  }
  col_begin.assign(ns + 1, 0);
  col_y.assign(ns, 0);
  for (int s = 0; s < ns; ++s) {
    col_begin[s] = static_cast<int>(cols.size());
    col_y[s] = -1;
    for (int c = 0; c < width; ++c) {
      if (!pattern[s][c]) continue;
      if (c >= nv && col_y[s] < 0) col_y[s] = static_cast<int>(cols.size());
      cols.push_back(c);
    }
    if (col_y[s] < 0) col_y[s] = static_cast<int>(cols.size());
  }
  col_begin[ns] = static_cast<int>(cols.size());

  affected.resize(nb);
  std::vector<bool> hot(ns);
  for (int b = 0; b < nb; ++b) {
    std::fill(hot.begin(), hot.end(), false);
    for (std::size_t q = 0; q < steps.size(); ++q) {
      const Step& st = steps[q];
      bool dep = st.block == b;
      for (int i = 0; i < st.num_inputs && !dep; ++i) dep = hot[input_signal[st.first_input + i]];
      if (!dep) continue;
      hot[st.signal] = true;
      affected[b].push_back(static_cast<int>(q));
    }
  }
  dhot.assign(ns, 0);
  // The source rows never change.
  rows.setZero(ns, width);
  drows.setZero(ns, width);
  for (int s = 0; s < ns; ++s) {
    if (arch->is_exogenous(s) && injection[s] >= 0) rows(s, injection[s]) = 1.0;
  }
  for (int j = 0; j < ny; ++j) {
    rows(y_sig[j], nv + j) = 1.0;
    if (injection[y_sig[j]] >= 0) rows(y_sig[j], injection[y_sig[j]]) += 1.0;
  }

  std::vector<bool> y_use(ny, false), y_meas(ny, false);
  for (int s : measured) {
    for (const int* c = ycols_of(s); c != cols_end(s); ++c) y_use[*c - nv] = y_meas[*c - nv] = true;
    if (ycols_of(s) != cols_end(s)) outputs_see_plant = true;
  }
  for (int s : arch->plant_input_signals()) {
    for (const int* c = ycols_of(s); c != cols_end(s); ++c) y_use[*c - nv] = true;
  }
  for (int t = 0; t < ny; ++t) {
    if (y_use[t]) y_used.push_back(t);
    if (y_meas[t]) y_measured.push_back(t);
  }
}

const Eigen::MatrixXcd* ClosedLoopFrequencyResponse::Impl::cached_response(int b, cd z, int k) {
  const Block& block = *arch->diagram().blocks[b].block;
  GridBlockCache& cache = grid_cache[b];
  if (cache.changes > kMaxChanges) return nullptr;
  if (cache.revision != block.revision()) {  // new values: start over, or give up on a tuned block
    if (cache.revision != 0) ++cache.changes;
    cache.revision = block.revision();
    if (cache.changes > kMaxChanges) {
      cache.g = std::vector<Eigen::MatrixXcd>();
      cache.have = std::vector<char>();
      return nullptr;
    }
    cache.g.resize(grid_size);
    cache.have.assign(grid_size, 0);
  }
  const auto at = static_cast<std::size_t>(k);
  if (!cache.have[at]) {
    block.frequency_response(z, cache.g[at]);
    cache.have[at] = 1;
  }
  return &cache.g[at];
}

void ClosedLoopFrequencyResponse::Impl::block_responses(cd z, int k) {
  const auto& blocks = arch->diagram().blocks;
  for (int b : active_blocks) {
    gp[b] = blocks[b].block->constant_response();
    if (gp[b] != nullptr) continue;
    gp[b] = k >= 0 ? cached_response(b, z, k) : nullptr;
    if (gp[b] != nullptr) continue;
    blocks[b].block->frequency_response(z, g[b]);
    gp[b] = &g[b];
  }
}

AEROTUNE_VECTOR_CLONES void ClosedLoopFrequencyResponse::Impl::controller_pass(cd z, int k) {
  block_responses(z, k);
  for (const Step& st : steps) {
    const Eigen::MatrixXcd& gb = *gp[st.block];
    cd* r = row(st.signal);
    for (const int* c = cols_of(st.signal); c != cols_end(st.signal); ++c) r[*c] = 0.0;
    for (int k = st.first_input; k < st.first_input + st.num_inputs; ++k) {
      const cd gij = gb(st.port, input_port[k]);
      if (gij == 0.0) continue;
      const int in = input_signal[k];
      const cd* src = row(in);
      for (const int* c = cols_of(in); c != cols_end(in); ++c) r[*c] += complex_mul(gij, src[*c]);
    }
    if (injection[st.signal] >= 0) r[injection[st.signal]] += 1.0;
  }
}

void ClosedLoopFrequencyResponse::Impl::derivative_pass(cd z, int param) {
  // Forward mode: d(row) of each controller output, given the value rows.
  // Only the steps downstream of the parameter's block can be nonzero; the
  // rest of drows stays zero.
  const ParameterRef& ref = arch->parameter_ref(param);
  arch->diagram().blocks[ref.block].block->frequency_response_derivative(z, ref.local, dg);
  if (dirty != nullptr) {
    for (int q : *dirty) {
      const int s = steps[q].signal;
      cd* d = drow(s);
      for (const int* c = cols_of(s); c != cols_end(s); ++c) d[*c] = 0.0;
      dhot[s] = 0;
    }
  }
  const std::vector<int>& todo = affected[ref.block];
  for (int q : todo) {
    const Step& st = steps[q];
    const Eigen::MatrixXcd& gb = *gp[st.block];
    cd* d = drow(st.signal);
    const bool own = st.block == ref.block;
    for (int k = st.first_input; k < st.first_input + st.num_inputs; ++k) {
      const int in = input_signal[k];
      const cd gij = gb(st.port, input_port[k]);
      if (gij != 0.0 && dhot[in]) {
        const cd* src = drow(in);
        for (const int* c = cols_of(in); c != cols_end(in); ++c) d[*c] += complex_mul(gij, src[*c]);
      }
      if (own) {
        const cd dgij = dg(st.port, input_port[k]);
        if (dgij != 0.0) {
          const cd* src = row(in);
          for (const int* c = cols_of(in); c != cols_end(in); ++c) {
            d[*c] += complex_mul(dgij, src[*c]);
          }
        }
      }
    }
    dhot[st.signal] = 1;
  }
  dirty = &todo;
}

// M = I - U_y P for one model, its factorisation and the columns `x_cols`
// of X = M^-1 U_v. Plain loops over the rows' patterns: Eigen's product
// dispatch costs more than the arithmetic at these sizes.
void ClosedLoopFrequencyResponse::Impl::factor(int m, const Eigen::MatrixXcd& p,
                                               const int* x_cols, int num_x_cols) {
  const auto& u_sig = arch->plant_input_signals();
  const cd* pp = p.data();  // pp[t + j ny] = P(t, j)
  cd* mm = lu[m].matrix(nu);  // factored in place
  cd* ur = u_rows.data();
  for (int i = 0; i < nu; ++i) {
    const int s = u_sig[i];
    const cd* r = row(s);
    if (nu == 4) {
      closure_row<4>(r, ycols_of(s), cols_end(s), pp, nv, ny, i, mm);
    } else {
      closure_row<0>(r, ycols_of(s), cols_end(s), pp, nv, ny, i, mm, nu);
    }
    // Only the columns of U_v that are solved for.
    for (int q = 0; q < num_x_cols; ++q) ur[i + x_cols[q] * nu] = r[x_cols[q]];
  }
  lu[m].factor();
  lu[m].solve_columns(u_rows, x_cols, num_x_cols, x_mat[m]);
}

// Closure for one model with plant response p (ny x nu):
// u = (I - U_y P)^-1 U_v v;  out = R_mv + R_my P X.
void ClosedLoopFrequencyResponse::Impl::close(int m, const Eigen::MatrixXcd& p,
                                              Eigen::MatrixXcd& out) {
  out.resize(static_cast<Eigen::Index>(measured.size()), nv);
  if (!outputs_see_plant) {
    for (std::size_t k = 0; k < measured.size(); ++k) {
      const cd* r = row(measured[k]);
      for (int c = 0; c < nv; ++c) out(static_cast<Eigen::Index>(k), c) = r[c];
    }
    return;
  }
  factor(m, p, all_x_cols.data(), nv);
  const Eigen::MatrixXcd& x = x_mat[m];
  Eigen::MatrixXcd& y = y_mat[m];
  y.resize(ny, nv);
  for (int c = 0; c < nv; ++c) {
    for (int t : y_used) {
      cd sum(0.0);
      for (int j = 0; j < nu; ++j) sum += complex_mul(p(t, j), x(j, c));
      y(t, c) = sum;
    }
  }
  for (std::size_t k = 0; k < measured.size(); ++k) {
    const int s = measured[k];
    const cd* r = row(s);
    for (int c = 0; c < nv; ++c) {
      cd sum = r[c];
      for (const int* t = ycols_of(s); t != cols_end(s); ++t) {
        sum += complex_mul(r[*t], y(*t - nv, c));
      }
      out(static_cast<Eigen::Index>(k), c) = sum;
    }
  }
}

// Derivative of the closure, after close() for the same model (lu, x_mat,
// y_mat valid) and derivative_pass() (drows valid):
// dX = M^-1 (dU_v + dU_y P X),  dout = dR_mv + dR_my Y + R_my P dX.
// Rows of drows the pass did not write are zero and skipped.
void ClosedLoopFrequencyResponse::Impl::close_derivative(int m, const Eigen::MatrixXcd& p,
                                                         Eigen::MatrixXcd& dout) {
  dout.resize(static_cast<Eigen::Index>(measured.size()), nv);
  if (!outputs_see_plant) {  // R_my = 0, hence dR_my = 0: dout = dR_mv
    for (std::size_t k = 0; k < measured.size(); ++k) {
      const cd* d = drow(measured[k]);
      for (int c = 0; c < nv; ++c) dout(static_cast<Eigen::Index>(k), c) = d[c];
    }
    return;
  }
  const auto& u_sig = arch->plant_input_signals();
  const Eigen::MatrixXcd& y = y_mat[m];
  bool any = false;
  for (int i = 0; i < nu; ++i) {
    const int s = u_sig[i];
    if (!dhot[s]) {
      for (int c = 0; c < nv; ++c) tmp(i, c) = 0.0;
      continue;
    }
    any = true;
    const cd* d = drow(s);
    for (int c = 0; c < nv; ++c) {
      cd sum(0.0);
      for (const int* t = ycols_of(s); t != cols_end(s); ++t) sum += complex_mul(d[*t], y(*t - nv, c));
      tmp(i, c) = sum + d[c];
    }
  }
  if (any) {
    lu[m].solve(tmp, dx);
    for (int c = 0; c < nv; ++c) {
      for (int t : y_measured) {
        cd sum(0.0);
        for (int j = 0; j < nu; ++j) sum += complex_mul(p(t, j), dx(j, c));
        dy(t, c) = sum;
      }
    }
  }
  for (std::size_t k = 0; k < measured.size(); ++k) {
    const int s = measured[k];
    const bool hot = dhot[s] != 0;
    cd* o = &dout(static_cast<Eigen::Index>(k), 0);
    const Eigen::Index stride = dout.rows();
    for (int c = 0; c < nv; ++c) {
      cd sum = hot ? drow(s)[c] : cd(0.0);
      if (hot) sum += paired_dot(drow(s), s, y, c);
      if (any) sum += paired_dot(row(s), s, dy, c);
      o[c * stride] = sum;
    }
  }
}

// sum_t r[nv + t] a(t, c) over the y columns of signal s's pattern, summed
// in the order of Eigen's vectorised inner product (the even and the odd
// terms apart, then the last of an odd count), which the dense closure used:
// so the derivative is the dense one bit for bit.
cd ClosedLoopFrequencyResponse::Impl::paired_dot(const cd* r, int s, const Eigen::MatrixXcd& a,
                                                 int c) const {
  const int paired = ny & ~1;
  cd even(0.0), odd(0.0), last(0.0);
  for (const int* t = ycols_of(s); t != cols_end(s); ++t) {
    const int i = *t - nv;
    const cd term = complex_mul(r[*t], a(i, c));
    if (i >= paired) {
      last = term;
    } else if (i % 2 == 0) {
      even += term;
    } else {
      odd += term;
    }
  }
  cd sum = even + odd;
  if (ny % 2 == 1) sum += last;
  return sum;
}

// Selected entries of the closure: with X = M^-1 U_v (M = I - U_y P),
// entry (o, i) = R_mv(o, i) + (R_my P)(o, :) X(:, i); a measured plant input
// u_t is X(t, i) itself (u = U_v v + U_y P u gives X = U_v + U_y P X). An
// output whose row has no y column is R_mv(o, i): no closure. Only the
// columns of X in entry_x_cols (set by evaluate_entries) are solved for.
void ClosedLoopFrequencyResponse::Impl::close_entries(
    int m, const Eigen::MatrixXcd& p, const std::vector<std::pair<int, int>>& entries,
    Eigen::MatrixXcd& out) {
  if (!entry_x_cols.empty()) {
    factor(m, p, entry_x_cols.data(), static_cast<int>(entry_x_cols.size()));
  }
  const Eigen::MatrixXcd& x = x_mat[m];
  ++entries_calls;
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const int o = entries[e].first, i = entries[e].second;
    const int t = measured_input[o];
    if (t >= 0) {
      out(static_cast<Eigen::Index>(e), m) = x(t, i);
      continue;
    }
    const int s = measured[o];
    const cd* r = row(s);
    if (ycols_of(s) == cols_end(s)) {
      out(static_cast<Eigen::Index>(e), m) = r[i];
      continue;
    }
    if (w_stamp[o] != entries_calls) {
      for (int j = 0; j < nu; ++j) {
        cd w(0.0);
        for (const int* c = ycols_of(s); c != cols_end(s); ++c) {
          w += complex_mul(r[*c], p(*c - nv, j));
        }
        w_rows(o, j) = w;
      }
      w_stamp[o] = entries_calls;
    }
    cd sum = r[i];
    for (int j = 0; j < nu; ++j) sum += complex_mul(w_rows(o, j), x(j, i));
    out(static_cast<Eigen::Index>(e), m) = sum;
  }
}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(const Architecture& architecture,
                                                         std::vector<std::string> inputs,
                                                         std::vector<std::string> outputs,
                                                         std::vector<double> grid_rad_s)
    : ClosedLoopFrequencyResponse(architecture, std::move(inputs), std::move(outputs),
                                  std::move(grid_rad_s), nullptr) {}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(
    const ClosedLoopFrequencyResponse& plant_source, std::vector<std::string> inputs,
    std::vector<std::string> outputs)
    : ClosedLoopFrequencyResponse(*plant_source.impl_->arch, std::move(inputs), std::move(outputs),
                                  plant_source.grid_, plant_source.impl_.get()) {}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(const Architecture& architecture,
                                                         std::vector<std::string> inputs,
                                                         std::vector<std::string> outputs,
                                                         std::vector<double> grid_rad_s,
                                                         const Impl* plant_source)
    : impl_(std::make_unique<Impl>()),
      inputs_(std::move(inputs)),
      outputs_(std::move(outputs)),
      grid_(std::move(grid_rad_s)) {
  Impl& im = *impl_;
  im.arch = &architecture;
  im.ns = architecture.num_signals();
  im.nv = static_cast<int>(inputs_.size());
  im.ny = static_cast<int>(architecture.plant_output_signals().size());
  im.nu = static_cast<int>(architecture.plant_input_signals().size());
  im.nm = architecture.num_models();
  im.width = im.nv + im.ny;
  im.injection.assign(im.ns, -1);
  for (int k = 0; k < im.nv; ++k) {
    const int s = architecture.signal_index(inputs_[k]);
    if (im.injection[s] >= 0) {
      throw InputError(fmt::format("frequency response: input '{}' named twice", inputs_[k]));
    }
    im.injection[s] = k;
  }
  for (const auto& name : outputs_) im.measured.push_back(architecture.signal_index(name));

  const double nyquist = M_PI / architecture.sample_time();
  for (double w : grid_) {
    if (!(w > 0.0) || !(w < nyquist)) {
      throw InputError(fmt::format(
          "frequency grid: {} rad/s is outside (0, Nyquist = {} rad/s)", w, nyquist));
    }
  }
  // The plant is fixed: its response on the grid once, per model, between
  // the diagram's plant channels only (the Hessenberg reduction depends on A
  // alone: the restricted evaluator is the full one's sub-block, to rounding).
  // An evaluator for other channels of the same loop takes both over.
  if (plant_source != nullptr) {
    im.plant_eval = plant_source->plant_eval;
    im.plant_grid = plant_source->plant_grid;
  } else {
    auto plant_grid = std::make_shared<std::vector<std::vector<Eigen::MatrixXcd>>>(im.nm);
    for (int m = 0; m < im.nm; ++m) {
      const StateSpace& full = architecture.plant(m).realization();
      const auto& in_ch = architecture.plant_input_channels(m);
      const auto& out_ch = architecture.plant_output_channels(m);
      Eigen::MatrixXd b(full.num_states(), im.nu), c(im.ny, full.num_states()), dd(im.ny, im.nu);
      for (int i = 0; i < im.nu; ++i) b.col(i) = full.b().col(in_ch[i]);
      for (int j = 0; j < im.ny; ++j) {
        c.row(j) = full.c().row(out_ch[j]);
        for (int i = 0; i < im.nu; ++i) dd(j, i) = full.d()(out_ch[j], in_ch[i]);
      }
      im.plant_eval.emplace_back(StateSpace(full.a(), b, c, dd, full.sample_time()));
      (*plant_grid)[m].resize(grid_.size());
      for (std::size_t k = 0; k < grid_.size(); ++k) {
        im.plant_eval[m].at_rad_s(grid_[k], (*plant_grid)[m][k]);
      }
    }
    im.plant_grid = std::move(plant_grid);
  }
  im.plant_memo.resize(Impl::kPlantMemo);
  for (auto& slot : im.plant_memo) slot.p.assign(im.nm, Eigen::MatrixXcd(im.ny, im.nu));

  const int nb = static_cast<int>(architecture.diagram().blocks.size());
  im.g.resize(nb);
  im.gp.assign(nb, nullptr);
  im.grid_cache.resize(nb);
  im.grid_size = grid_.size();
  im.compile();
  im.measured_input.assign(im.measured.size(), -1);
  for (std::size_t k = 0; k < im.measured.size(); ++k) {
    for (int t = 0; t < im.nu; ++t) {
      if (architecture.plant_input_signals()[t] == im.measured[k]) im.measured_input[k] = t;
    }
  }
  im.w_rows.resize(static_cast<Eigen::Index>(im.measured.size()), im.nu);
  im.w_stamp.assign(im.measured.size(), 0);
  im.u_rows.resize(im.nu, im.nv);
  im.tmp.resize(im.nu, im.nv);
  im.dx.resize(im.nu, im.nv);
  im.dy.setZero(im.ny, im.nv);
  im.lu.resize(im.nm);
  im.x_mat.assign(im.nm, Eigen::MatrixXcd::Zero(im.nu, im.nv));
  im.y_mat.assign(im.nm, Eigen::MatrixXcd::Zero(im.ny, im.nv));
  im.entry_x_cols.reserve(static_cast<std::size_t>(im.nv));
  im.x_col_stamp.assign(static_cast<std::size_t>(im.nv), 0);
  for (int c = 0; c < im.nv; ++c) im.all_x_cols.push_back(c);
}

ClosedLoopFrequencyResponse::~ClosedLoopFrequencyResponse() = default;
ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(ClosedLoopFrequencyResponse&&) noexcept =
    default;

int ClosedLoopFrequencyResponse::num_models() const { return impl_->nm; }

namespace {
cd z_of(double w, double ts) { return std::polar(1.0, w * ts); }
}  // namespace

void ClosedLoopFrequencyResponse::evaluate(int k, std::vector<Eigen::MatrixXcd>& out) {
  Impl& im = *impl_;
  im.controller_pass(z_of(grid_.at(k), im.arch->sample_time()), k);
  out.resize(im.nm);
  for (int m = 0; m < im.nm; ++m) im.close(m, (*im.plant_grid)[m][k], out[m]);
}

void ClosedLoopFrequencyResponse::evaluate_entries(int k,
                                                   const std::vector<std::pair<int, int>>& entries,
                                                   Eigen::MatrixXcd& out) {
  Impl& im = *impl_;
  for (const auto& e : entries) {
    if (e.first < 0 || e.first >= num_outputs() || e.second < 0 || e.second >= num_inputs()) {
      throw InputError(fmt::format("frequency response: entry ({}, {}) outside {} x {}", e.first,
                                   e.second, num_outputs(), num_inputs()));
    }
  }
  // The columns of X the entries read: an output that sees no plant reads none.
  ++im.entries_calls;
  im.entry_x_cols.clear();
  for (const auto& e : entries) {
    const int s = im.measured[e.first];
    const bool needs_x = im.measured_input[e.first] >= 0 || im.ycols_of(s) != im.cols_end(s);
    if (needs_x && im.x_col_stamp[e.second] != im.entries_calls) {
      im.x_col_stamp[e.second] = im.entries_calls;
      im.entry_x_cols.push_back(e.second);
    }
  }
  im.controller_pass(z_of(grid_.at(k), im.arch->sample_time()), k);
  out.resize(static_cast<Eigen::Index>(entries.size()), im.nm);
  for (int m = 0; m < im.nm; ++m) im.close_entries(m, (*im.plant_grid)[m][k], entries, out);
}

void ClosedLoopFrequencyResponse::Impl::plant_at_w(double w) {
  for (const PlantAt& slot : plant_memo) {
    if (slot.w == w) {
      plant_at = &slot.p;
      return;
    }
  }
  PlantAt& slot = plant_memo[static_cast<std::size_t>(plant_memo_next)];
  plant_memo_next = (plant_memo_next + 1) % kPlantMemo;
  for (int m = 0; m < nm; ++m) plant_eval[m].at_rad_s(w, slot.p[m]);
  slot.w = w;
  plant_at = &slot.p;
}

void ClosedLoopFrequencyResponse::evaluate_at(double w, std::vector<Eigen::MatrixXcd>& out) {
  Impl& im = *impl_;
  im.controller_pass(z_of(w, im.arch->sample_time()), -1);
  out.resize(im.nm);
  // Outputs that see no plant (a controller block's own response) need no
  // plant response: at an off-grid point that is most of the cost.
  im.plant_at = &im.plant_memo.front().p;
  if (im.outputs_see_plant) im.plant_at_w(w);
  for (int m = 0; m < im.nm; ++m) im.close(m, (*im.plant_at)[m], out[m]);
}

void ClosedLoopFrequencyResponse::evaluate_with_derivatives(
    int k, const std::vector<int>& params, std::vector<Eigen::MatrixXcd>& out,
    std::vector<std::vector<Eigen::MatrixXcd>>& dout) {
  Impl& im = *impl_;
  const cd z = z_of(grid_.at(k), im.arch->sample_time());
  im.controller_pass(z, k);
  out.resize(im.nm);
  dout.resize(im.nm);
  for (int m = 0; m < im.nm; ++m) dout[m].resize(params.size());
  // Derivative rows do not depend on the model: one pass per parameter,
  // then each model's closure derivative from its kept factorisation.
  for (int m = 0; m < im.nm; ++m) im.close(m, (*im.plant_grid)[m][k], out[m]);
  for (std::size_t j = 0; j < params.size(); ++j) {
    im.derivative_pass(z, params[j]);
    for (int m = 0; m < im.nm; ++m) im.close_derivative(m, (*im.plant_grid)[m][k], dout[m][j]);
  }
}

void ClosedLoopFrequencyResponse::evaluate_with_derivatives_at(
    double w, const std::vector<int>& params, std::vector<Eigen::MatrixXcd>& out,
    std::vector<std::vector<Eigen::MatrixXcd>>& dout) {
  Impl& im = *impl_;
  evaluate_at(w, out);  // fills plant_at and the value rows
  const cd z = z_of(w, im.arch->sample_time());
  dout.resize(im.nm);
  for (int m = 0; m < im.nm; ++m) dout[m].resize(params.size());
  for (std::size_t j = 0; j < params.size(); ++j) {
    im.derivative_pass(z, params[j]);
    for (int m = 0; m < im.nm; ++m) im.close_derivative(m, (*im.plant_at)[m], dout[m][j]);
  }
}

}  // namespace aerotune
