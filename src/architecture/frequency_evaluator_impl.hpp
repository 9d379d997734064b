// The closed-loop frequency evaluator's private state, shared by its
// point-by-point evaluation (frequency_evaluator.cpp) and its whole-grid
// sweep (grid_sweep.cpp).
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "kernels/small_lu.hpp"

namespace aerotune {

namespace frequency_detail {

using cd = std::complex<double>;
// A signal's coefficients over the sources [v; y] are one row: row-major so
// that the row operations of the sweep run over contiguous memory.
using RowMatrix = Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The point z = e^{j w Ts} of frequency w (rad/s): every path evaluates the
// blocks at the same z, so that they agree to the bit.
inline cd z_of(double w, double ts) { return std::polar(1.0, w * ts); }

}  // namespace frequency_detail

struct ClosedLoopFrequencyResponse::Impl {
  using cd = frequency_detail::cd;
  using RowMatrix = frequency_detail::RowMatrix;
  const Architecture* arch = nullptr;
  int ns = 0, nv = 0, ny = 0, nu = 0, nm = 0, width = 0;
  int only_model = -1;  // the architecture's model that is model 0, or -1: all models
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
  // a tune. A block with a tunable parameter, or whose response has changed
  // more than kMaxChanges times, is a tuned one and is not cached.
  struct GridBlockCache {
    std::uint64_t revision = 0;  // of the responses held (0: none)
    int changes = 0;
    std::vector<Eigen::MatrixXcd> g;  // per grid point
    std::vector<char> have;
  };
  static constexpr int kMaxChanges = 2;
  std::vector<char> tuned;  // per block: has a tunable parameter (never cached)
  std::vector<GridBlockCache> grid_cache;
  std::size_t grid_size = 0;
  void block_responses(cd z, int k);
  // Block b's grid cache, emptied if its revision changed, or null when b
  // is not cached (a tuned block).
  GridBlockCache* grid_cache_of(int b);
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
  std::vector<kernels::SmallLu> lu;
  std::vector<Eigen::MatrixXcd> x_mat, y_mat;

  cd* row(int s) { return rows.data() + static_cast<std::ptrdiff_t>(s) * width; }
  cd* drow(int s) { return drows.data() + static_cast<std::ptrdiff_t>(s) * width; }
  const int* cols_of(int s) const { return cols.data() + col_begin[s]; }
  const int* cols_end(int s) const { return cols.data() + col_begin[s + 1]; }
  const int* ycols_of(int s) const { return cols.data() + col_y[s]; }

  void compile();
  void controller_pass(cd z, int k);  // k: grid index, or -1 off the grid
  void derivative_pass(cd z, int param);
  void derivatives(cd z, int k, const std::vector<int>& params,
                   std::vector<std::vector<Eigen::MatrixXcd>>& dout);
  void factor(int m, const Eigen::MatrixXcd& p, const int* x_cols, int num_x_cols);
  void close(int m, const Eigen::MatrixXcd& p, Eigen::MatrixXcd& out);
  void close_derivative(int m, const Eigen::MatrixXcd& p, Eigen::MatrixXcd& dout);
  cd paired_dot(const cd* r, int s, const Eigen::MatrixXcd& a, int c) const;
  void select_entries(const std::vector<std::pair<int, int>>& entries);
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

  // The whole-grid sweep (evaluate_entries_on_grid, grid_sweep.cpp) takes
  // kLanes grid points at a time. Each pattern entry of every signal holds
  // one value per lane, real and imaginary parts apart, so that one pass
  // over the controller program serves every lane and its complex products
  // run across lanes in vector registers. Each lane's arithmetic is that of
  // controller_pass, factor and close_entries at its point, in their order:
  // the same bits as evaluate_entries there. Loops of more than
  // kernels::kMaxLaneSize plant inputs are swept point by point.
  static constexpr int kLanes = kernels::kLanes;
  struct Sweep {
    bool ready = false;
    std::vector<int> entry_of;  // [s * width + c]: index into cols, or -1 outside the pattern
    // Per step input q: the (source, target) entries its coefficient
    // multiplies and adds to, ops[op_begin[q] .. op_begin[q + 1]).
    std::vector<int> op_begin;
    std::vector<std::pair<int, int>> ops;
    std::vector<int> injection_entry;  // per step: the entry its injection adds 1 to, or -1
    std::vector<int> step_of_input;    // per step input q: its step, or -1 (a step left out)
    std::vector<double> re, im;        // signal values: [e * kLanes + l]
    // The step input coefficients the current chunk reads: per q, kLanes
    // values (in g_re/g_im for a stateless block, else in the fixed or
    // tuned arrays below), and whether no lane, some or all are zero (0, 1, 2).
    std::vector<double> g_re, g_im;  // [q * kLanes + l]
    std::vector<const double*> q_re, q_im;
    std::vector<char> q_zero;
    // Coefficients of a cached (fixed) block's step inputs on the padded
    // grid while the block's revision holds (0: none): per q, [k]; and
    // their zero kind per chunk.
    std::vector<std::uint64_t> fixed_revision;
    std::vector<std::vector<double>> fixed_re, fixed_im;
    std::vector<std::vector<char>> fixed_zero;
    // The closure M = I - U_y P of one model ([(i * nu + j) * kLanes + l]),
    // factored in place by kernels::lu_factor_lanes, and X's columns
    // ([(c * nu + j) * kLanes + l]).
    std::vector<double> m_re, m_im;
    std::vector<double> pivot_rows, inverse_re, inverse_im;
    std::vector<double> x_re, x_im;
    // The grid's size in whole chunks (the lanes past its end repeat its
    // last point), and the plant on it: [((m * ny + t) * nu + j) * padded_size + k].
    std::size_t padded_size = 0;
    std::vector<double> p_re, p_im;
    // Per block: its constant response (a stateless block), or null; and
    // whether its grid cache serves this chunk (a fixed block).
    std::vector<const Eigen::MatrixXcd*> constant;
    std::vector<char> cached;
    // A tuned block's responses at the chunk's lanes (Block's lane layout).
    std::vector<std::vector<double>> tuned_re, tuned_im;
  } sweep;
  void prepare_sweep();
  void sweep_controller(const std::vector<double>& grid, int k0);
  void sweep_fixed_coefficients(const std::vector<double>& grid, std::size_t q);
  void sweep_closure(int m, int k0);
  void sweep_solve();
  void sweep_entries(int m, int l, int k, const std::vector<std::pair<int, int>>& entries,
                     Eigen::MatrixXcd& out);
  // Whether none, some or all of kLanes coefficients are zero (0, 1, 2).
  static char zero_kind(const double* re, const double* im) {
    int zeros = 0;
    for (int l = 0; l < kLanes; ++l) {
      if (re[l] == 0.0 && im[l] == 0.0) ++zeros;
    }
    return zeros == 0 ? 0 : (zeros == kLanes ? 2 : 1);
  }
  cd sweep_value(int s, int c, int l) const {
    const int e = sweep.entry_of[static_cast<std::size_t>(s) * width + c];
    if (e < 0) return cd(0.0);
    const std::size_t at = static_cast<std::size_t>(e) * kLanes + l;
    return cd(sweep.re[at], sweep.im[at]);
  }
};

}  // namespace aerotune
