#include "aerotune/architecture/frequency_evaluator.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/error.hpp"
#include "aerotune/lti/complex_arithmetic.hpp"
#include "aerotune/lti/frequency_response.hpp"

namespace aerotune {

using cd = std::complex<double>;
// A signal's coefficients over the sources [v; y] are one row: row-major so
// that the row operations of the sweep run over contiguous memory.
using RowMatrix = Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {


// LU with partial pivoting of a small square matrix (the closure is
// plant-inputs sized): Eigen's blocked LU and triangular solves cost several
// times the arithmetic at this size. Allocation-free once sized.
class SmallLu {
 public:
  void compute(const Eigen::MatrixXcd& m) {
    const Eigen::Index n = m.rows();
    lu_ = m;
    perm_.resize(static_cast<std::size_t>(n));
    inverse_diagonal_.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::Index pivot = k;
      double best = std::norm(lu_(k, k));
      for (Eigen::Index i = k + 1; i < n; ++i) {
        const double v = std::norm(lu_(i, k));
        if (v > best) {
          best = v;
          pivot = i;
        }
      }
      perm_[static_cast<std::size_t>(k)] = static_cast<int>(pivot);
      if (pivot != k) lu_.row(k).swap(lu_.row(pivot));
      const cd d = lu_(k, k);
      const cd inv = 1.0 / d;  // singular: inf/NaN in the solve, as a singular loop should
      inverse_diagonal_(k) = inv;
      if (d == 0.0) continue;
      for (Eigen::Index i = k + 1; i < n; ++i) {
        const cd l = complex_mul(lu_(i, k), inv);
        lu_(i, k) = l;
        if (l != 0.0) {
          for (Eigen::Index j = k + 1; j < n; ++j) lu_(i, j) -= complex_mul(l, lu_(k, j));
        }
      }
    }
  }
  // x = M^-1 rhs, into x (resized once).
  template <typename Rhs>
  void solve(const Rhs& rhs, Eigen::MatrixXcd& x) const {
    const Eigen::Index n = lu_.rows();
    x = rhs;
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Index p = perm_[static_cast<std::size_t>(k)];
      if (p != k) x.row(k).swap(x.row(p));
    }
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
      for (Eigen::Index i = 1; i < n; ++i) {
        cd sum = x(i, c);
        for (Eigen::Index j = 0; j < i; ++j) sum -= complex_mul(lu_(i, j), x(j, c));
        x(i, c) = sum;
      }
      for (Eigen::Index i = n - 1; i >= 0; --i) {
        cd sum = x(i, c);
        for (Eigen::Index j = i + 1; j < n; ++j) sum -= complex_mul(lu_(i, j), x(j, c));
        x(i, c) = complex_mul(sum, inverse_diagonal_(i));
      }
    }
  }

 private:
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
  // frequency order, with its input signals flattened.
  struct Step {
    int block = 0, port = 0, signal = 0;
    int first_input = 0, num_inputs = 0;  // into step_inputs
  };
  std::vector<Step> steps;
  std::vector<int> step_inputs;
  std::vector<int> active_blocks;  // blocks with a used output (their response is needed)
  // Block-driven signals some step reads before the step that writes them
  // (possible only through a structurally zero dependence): they read zero.
  std::vector<int> stale_rows;
  // Per block: the steps whose rows depend on that block's parameters.
  std::vector<std::vector<int>> affected;
  const std::vector<int>* dirty = nullptr;  // steps the last derivative pass wrote
  // plant_grid[m][k]: plant response (plant_outputs x plant_inputs) at grid point k.
  std::vector<std::vector<Eigen::MatrixXcd>> plant_grid;
  // Per model: the plant restricted to the diagram's plant channels (so an
  // off-grid point solves only for the inputs the loop uses).
  std::vector<FrequencyResponseEvaluator> plant_eval;
  std::vector<Eigen::MatrixXcd> plant_at;  // per model, for _at

  // Scratch. rows/drows hold every signal's coefficients and their
  // derivative; rows outside the steps are constant (set at construction),
  // and drows outside the last pass's steps are zero.
  RowMatrix rows, drows;
  std::vector<Eigen::MatrixXcd> g;  // per block response at the current z
  Eigen::MatrixXcd dg;
  Eigen::MatrixXcd u_rows, m_mat, du_rows, dx, dy, tmp;
  // Per-model closure state, kept for the derivative passes.
  std::vector<SmallLu> lu;
  std::vector<Eigen::MatrixXcd> x_mat, y_mat;

  void compile();
  void controller_pass(cd z);
  void derivative_pass(cd z, int param);
  void factor(int m, const Eigen::MatrixXcd& p);
  void close(int m, const Eigen::MatrixXcd& p, Eigen::MatrixXcd& out);
  void close_derivative(int m, const Eigen::MatrixXcd& p, Eigen::MatrixXcd& dout);
  void close_entries(int m, const Eigen::MatrixXcd& p,
                     const std::vector<std::pair<int, int>>& entries, Eigen::MatrixXcd& out);

  // For close_entries: the plant input (index into plant_input_signals) each
  // measured signal is, or -1; and per measured signal R_my P (1 x nu).
  std::vector<int> measured_input;
  Eigen::MatrixXcd w_rows;
  std::vector<long long> w_stamp;  // close_entries call that last filled a row of w_rows
  long long entries_calls = 0;
};

void ClosedLoopFrequencyResponse::Impl::compile() {
  const int nb = static_cast<int>(arch->diagram().blocks.size());
  std::vector<bool> block_driven(ns, false), active(nb, false);
  for (const auto& port : arch->frequency_order()) {
    const int s = arch->block_output_signals(port.block)[port.port];
    if (s < 0) continue;
    Step st;
    st.block = port.block;
    st.port = port.port;
    st.signal = s;
    st.first_input = static_cast<int>(step_inputs.size());
    const auto& ins = arch->block_input_signals(port.block);
    st.num_inputs = static_cast<int>(ins.size());
    step_inputs.insert(step_inputs.end(), ins.begin(), ins.end());
    steps.push_back(st);
    block_driven[s] = true;
    active[port.block] = true;
  }
  for (int b = 0; b < nb; ++b) {
    if (active[b]) active_blocks.push_back(b);
  }
  std::vector<bool> written(ns, false), stale(ns, false);
  for (const Step& st : steps) {
    for (int i = 0; i < st.num_inputs; ++i) {
      const int in = step_inputs[st.first_input + i];
      if (block_driven[in] && !written[in] && !stale[in]) {
        stale[in] = true;
        stale_rows.push_back(in);
      }
    }
    written[st.signal] = true;
  }
  affected.resize(nb);
  std::vector<bool> hot(ns);
  for (int b = 0; b < nb; ++b) {
    std::fill(hot.begin(), hot.end(), false);
    for (std::size_t q = 0; q < steps.size(); ++q) {
      const Step& st = steps[q];
      bool dep = st.block == b;
      for (int i = 0; i < st.num_inputs && !dep; ++i) dep = hot[step_inputs[st.first_input + i]];
      if (!dep) continue;
      hot[st.signal] = true;
      affected[b].push_back(static_cast<int>(q));
    }
  }
  // The source rows never change.
  rows.setZero(ns, width);
  drows.setZero(ns, width);
  for (int s = 0; s < ns; ++s) {
    if (arch->is_exogenous(s) && injection[s] >= 0) rows(s, injection[s]) = 1.0;
  }
  const auto& y_sig = arch->plant_output_signals();
  for (int j = 0; j < ny; ++j) {
    rows(y_sig[j], nv + j) = 1.0;
    if (injection[y_sig[j]] >= 0) rows(y_sig[j], injection[y_sig[j]]) += 1.0;
  }
}

void ClosedLoopFrequencyResponse::Impl::controller_pass(cd z) {
  const auto& blocks = arch->diagram().blocks;
  for (int s : stale_rows) rows.row(s).setZero();
  for (int b : active_blocks) blocks[b].block->frequency_response(z, g[b]);
  for (const Step& st : steps) {
    const Eigen::MatrixXcd& gb = g[st.block];
    const int* ins = step_inputs.data() + st.first_input;
    auto row = rows.row(st.signal);
    row.setZero();
    for (int i = 0; i < st.num_inputs; ++i) {
      const cd gij = gb(st.port, i);
      if (gij != 0.0) row += gij * rows.row(ins[i]);
    }
    if (injection[st.signal] >= 0) rows(st.signal, injection[st.signal]) += 1.0;
  }
}

void ClosedLoopFrequencyResponse::Impl::derivative_pass(cd z, int param) {
  // Forward mode: d(row) of each controller output, given the value rows.
  // Only the steps downstream of the parameter's block can be nonzero; the
  // rest of drows stays zero.
  const ParameterRef& ref = arch->parameter_ref(param);
  arch->diagram().blocks[ref.block].block->frequency_response_derivative(z, ref.local, dg);
  if (dirty != nullptr) {
    for (int q : *dirty) drows.row(steps[q].signal).setZero();
  }
  const std::vector<int>& todo = affected[ref.block];
  for (int q : todo) {
    const Step& st = steps[q];
    const Eigen::MatrixXcd& gb = g[st.block];
    const int* ins = step_inputs.data() + st.first_input;
    auto row = drows.row(st.signal);
    const bool own = st.block == ref.block;
    for (int i = 0; i < st.num_inputs; ++i) {
      const cd gij = gb(st.port, i);
      if (gij != 0.0) row += gij * drows.row(ins[i]);
      if (own) {
        const cd dgij = dg(st.port, i);
        if (dgij != 0.0) row += dgij * rows.row(ins[i]);
      }
    }
  }
  dirty = &todo;
}

// M = I - U_y P for one model, its factorisation and X = M^-1 U_v. Plain
// loops: Eigen's product dispatch costs more than the arithmetic at these
// sizes.
void ClosedLoopFrequencyResponse::Impl::factor(int m, const Eigen::MatrixXcd& p) {
  const auto& u_sig = arch->plant_input_signals();
  for (int i = 0; i < nu; ++i) {
    const cd* uy = rows.row(u_sig[i]).data() + nv;
    for (int j = 0; j < nu; ++j) {
      cd sum = i == j ? cd(1.0) : cd(0.0);
      for (int t = 0; t < ny; ++t) sum -= complex_mul(uy[t], p(t, j));
      m_mat(i, j) = sum;
    }
    u_rows.row(i).head(nv) = rows.row(u_sig[i]).head(nv);
  }
  lu[m].compute(m_mat);
  lu[m].solve(u_rows.leftCols(nv), x_mat[m]);
}

// Closure for one model with plant response p (ny x nu):
// u = (I - U_y P)^-1 U_v v;  out = R_mv + R_my P X.
void ClosedLoopFrequencyResponse::Impl::close(int m, const Eigen::MatrixXcd& p,
                                              Eigen::MatrixXcd& out) {
  factor(m, p);
  const Eigen::MatrixXcd& x = x_mat[m];
  Eigen::MatrixXcd& y = y_mat[m];
  y.resize(ny, nv);
  for (int c = 0; c < nv; ++c) {
    for (int t = 0; t < ny; ++t) {
      cd sum(0.0);
      for (int j = 0; j < nu; ++j) sum += complex_mul(p(t, j), x(j, c));
      y(t, c) = sum;
    }
  }
  out.resize(static_cast<Eigen::Index>(measured.size()), nv);
  for (std::size_t k = 0; k < measured.size(); ++k) {
    const cd* r = rows.row(measured[k]).data();
    for (int c = 0; c < nv; ++c) {
      cd sum = r[c];
      for (int t = 0; t < ny; ++t) sum += complex_mul(r[nv + t], y(t, c));
      out(static_cast<Eigen::Index>(k), c) = sum;
    }
  }
}

// Derivative of the closure, after close() for the same model (lu, x_mat,
// y_mat valid) and derivative_pass() (drows valid):
// dX = M^-1 (dU_v + dU_y P X),  dout = dR_mv + dR_my Y + R_my P dX.
void ClosedLoopFrequencyResponse::Impl::close_derivative(int m, const Eigen::MatrixXcd& p,
                                                         Eigen::MatrixXcd& dout) {
  const auto& u_sig = arch->plant_input_signals();
  for (int i = 0; i < nu; ++i) du_rows.row(i) = drows.row(u_sig[i]);
  tmp.noalias() = du_rows.rightCols(ny).lazyProduct(y_mat[m]);
  tmp += du_rows.leftCols(nv);
  lu[m].solve(tmp, dx);
  dy.noalias() = p.lazyProduct(dx);
  dout.resize(static_cast<Eigen::Index>(measured.size()), nv);
  for (std::size_t k = 0; k < measured.size(); ++k) {
    dout.row(k) = drows.row(measured[k]).leftCols(nv);
    dout.row(k).noalias() += drows.row(measured[k]).rightCols(ny).lazyProduct(y_mat[m]);
    dout.row(k).noalias() += rows.row(measured[k]).rightCols(ny).lazyProduct(dy);
  }
}

// Selected entries of the closure: with X = M^-1 U_v (M = I - U_y P),
// entry (o, i) = R_mv(o, i) + (R_my P)(o, :) X(:, i); a measured plant input
// u_t is X(t, i) itself (u = U_v v + U_y P u gives X = U_v + U_y P X).
void ClosedLoopFrequencyResponse::Impl::close_entries(
    int m, const Eigen::MatrixXcd& p, const std::vector<std::pair<int, int>>& entries,
    Eigen::MatrixXcd& out) {
  factor(m, p);
  const Eigen::MatrixXcd& x = x_mat[m];
  ++entries_calls;
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const int o = entries[e].first, i = entries[e].second;
    const int t = measured_input[o];
    if (t >= 0) {
      out(static_cast<Eigen::Index>(e), m) = x(t, i);
      continue;
    }
    const cd* r = rows.row(measured[o]).data();
    if (w_stamp[o] != entries_calls) {
      for (int j = 0; j < nu; ++j) {
        cd w(0.0);
        for (int t = 0; t < ny; ++t) w += complex_mul(r[nv + t], p(t, j));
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
  im.plant_grid.resize(im.nm);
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
    im.plant_grid[m].resize(grid_.size());
    for (std::size_t k = 0; k < grid_.size(); ++k) {
      im.plant_eval[m].at_rad_s(grid_[k], im.plant_grid[m][k]);
    }
  }
  im.plant_at.assign(im.nm, Eigen::MatrixXcd(im.ny, im.nu));

  const int nb = static_cast<int>(architecture.diagram().blocks.size());
  im.g.resize(nb);
  im.compile();
  im.measured_input.assign(im.measured.size(), -1);
  for (std::size_t k = 0; k < im.measured.size(); ++k) {
    for (int t = 0; t < im.nu; ++t) {
      if (architecture.plant_input_signals()[t] == im.measured[k]) im.measured_input[k] = t;
    }
  }
  im.w_rows.resize(static_cast<Eigen::Index>(im.measured.size()), im.nu);
  im.w_stamp.assign(im.measured.size(), 0);
  im.u_rows.resize(im.nu, im.width);
  im.m_mat.resize(im.nu, im.nu);
  im.du_rows.resize(im.nu, im.width);
  im.lu.resize(im.nm);
  im.x_mat.resize(im.nm);
  im.y_mat.resize(im.nm);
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
  im.controller_pass(z_of(grid_.at(k), im.arch->sample_time()));
  out.resize(im.nm);
  for (int m = 0; m < im.nm; ++m) im.close(m, im.plant_grid[m][k], out[m]);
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
  im.controller_pass(z_of(grid_.at(k), im.arch->sample_time()));
  out.resize(static_cast<Eigen::Index>(entries.size()), im.nm);
  for (int m = 0; m < im.nm; ++m) im.close_entries(m, im.plant_grid[m][k], entries, out);
}

void ClosedLoopFrequencyResponse::evaluate_at(double w, std::vector<Eigen::MatrixXcd>& out) {
  Impl& im = *impl_;
  im.controller_pass(z_of(w, im.arch->sample_time()));
  out.resize(im.nm);
  for (int m = 0; m < im.nm; ++m) {
    im.plant_eval[m].at_rad_s(w, im.plant_at[m]);
    im.close(m, im.plant_at[m], out[m]);
  }
}

void ClosedLoopFrequencyResponse::evaluate_with_derivatives(
    int k, const std::vector<int>& params, std::vector<Eigen::MatrixXcd>& out,
    std::vector<std::vector<Eigen::MatrixXcd>>& dout) {
  Impl& im = *impl_;
  const cd z = z_of(grid_.at(k), im.arch->sample_time());
  im.controller_pass(z);
  out.resize(im.nm);
  dout.resize(im.nm);
  for (int m = 0; m < im.nm; ++m) dout[m].resize(params.size());
  // Derivative rows do not depend on the model: one pass per parameter,
  // then each model's closure derivative from its kept factorisation.
  for (int m = 0; m < im.nm; ++m) im.close(m, im.plant_grid[m][k], out[m]);
  for (std::size_t j = 0; j < params.size(); ++j) {
    im.derivative_pass(z, params[j]);
    for (int m = 0; m < im.nm; ++m) im.close_derivative(m, im.plant_grid[m][k], dout[m][j]);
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
    for (int m = 0; m < im.nm; ++m) im.close_derivative(m, im.plant_at[m], dout[m][j]);
  }
}

}  // namespace aerotune
