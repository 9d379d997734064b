#include "aerotune/architecture/frequency_evaluator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"
#include "kernels/complex_arithmetic.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "kernels/small_lu.hpp"
#include "architecture/frequency_evaluator_impl.hpp"
#include "kernels/instruction_sets.hpp"

namespace aerotune {

using cd = std::complex<double>;

namespace {

using kernels::complex_mul;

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

}  // namespace

using frequency_detail::RowMatrix;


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

ClosedLoopFrequencyResponse::Impl::GridBlockCache* ClosedLoopFrequencyResponse::Impl::grid_cache_of(
    int b) {
  const Block& block = *arch->diagram().blocks[b].block;
  GridBlockCache& cache = grid_cache[b];
  if (cache.changes > kMaxChanges || tuned[b]) return nullptr;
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
  return &cache;
}

const Eigen::MatrixXcd* ClosedLoopFrequencyResponse::Impl::cached_response(int b, cd z, int k) {
  GridBlockCache* cache = grid_cache_of(b);
  if (cache == nullptr) return nullptr;
  const auto at = static_cast<std::size_t>(k);
  if (!cache->have[at]) {
    arch->diagram().blocks[b].block->frequency_response(z, cache->g[at]);
    cache->have[at] = 1;
  }
  return &cache->g[at];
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

// dout[m][j] = d out[m] / d params[j] at z (grid point k, or -1 off the
// grid: plant_at), after the value pass and close() of every model. The
// derivative rows do not depend on the model: one pass per parameter, then
// each model's closure derivative from its kept factorisation. A parameter
// whose block no step depends on (a feedforward gain, seen from a loop's
// own channel) moves no requested output: it gets the zero the pass would
// give, without the pass.
void ClosedLoopFrequencyResponse::Impl::derivatives(
    cd z, int k, const std::vector<int>& params, std::vector<std::vector<Eigen::MatrixXcd>>& dout) {
  dout.resize(nm);
  for (int m = 0; m < nm; ++m) dout[m].resize(params.size());
  for (std::size_t j = 0; j < params.size(); ++j) {
    if (affected[arch->parameter_ref(params[j]).block].empty()) {
      for (int m = 0; m < nm; ++m) {
        dout[m][j].setZero(static_cast<Eigen::Index>(measured.size()), nv);
      }
      continue;
    }
    derivative_pass(z, params[j]);
    for (int m = 0; m < nm; ++m) {
      close_derivative(m, k >= 0 ? (*plant_grid)[m][k] : (*plant_at)[m], dout[m][j]);
    }
  }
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

namespace {
int checked_model(const Architecture& architecture, int model) {
  if (model < 0 || model >= architecture.num_models()) {
    throw InputError(fmt::format("frequency response: model index {} out of range (the loop has {})",
                                 model, architecture.num_models()));
  }
  return model;
}
}  // namespace

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(const Architecture& architecture,
                                                         std::vector<std::string> inputs,
                                                         std::vector<std::string> outputs,
                                                         std::vector<double> grid_rad_s)
    : ClosedLoopFrequencyResponse(architecture, std::move(inputs), std::move(outputs),
                                  std::move(grid_rad_s), nullptr, -1) {}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(const Architecture& architecture,
                                                         int model, std::vector<std::string> inputs,
                                                         std::vector<std::string> outputs,
                                                         std::vector<double> grid_rad_s)
    : ClosedLoopFrequencyResponse(architecture, std::move(inputs), std::move(outputs),
                                  std::move(grid_rad_s), nullptr, checked_model(architecture, model)) {}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(
    const ClosedLoopFrequencyResponse& plant_source, std::vector<std::string> inputs,
    std::vector<std::string> outputs)
    : ClosedLoopFrequencyResponse(*plant_source.impl_->arch, std::move(inputs), std::move(outputs),
                                  plant_source.grid_, plant_source.impl_.get(),
                                  plant_source.impl_->only_model) {}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(const Architecture& architecture,
                                                         std::vector<std::string> inputs,
                                                         std::vector<std::string> outputs,
                                                         std::vector<double> grid_rad_s,
                                                         const Impl* plant_source, int only_model)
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
  im.only_model = only_model;
  im.nm = only_model >= 0 ? 1 : architecture.num_models();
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
      const int model = only_model >= 0 ? only_model : m;
      const StateSpace& full = architecture.plant(model).realization();
      const auto& in_ch = architecture.plant_input_channels(model);
      const auto& out_ch = architecture.plant_output_channels(model);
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
  // A block with a tunable parameter changes at every parameter point: it
  // is never cached (filling its grid cache would be wasted).
  im.tuned.assign(nb, 0);
  for (int p : architecture.tunable_parameters()) im.tuned[architecture.parameter_ref(p).block] = 1;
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


// Checks a request's entries and sets entry_x_cols to the columns of X they
// read (an output that sees no plant reads none).
void ClosedLoopFrequencyResponse::Impl::select_entries(
    const std::vector<std::pair<int, int>>& entries) {
  const int num_outputs = static_cast<int>(measured.size());
  for (const auto& e : entries) {
    if (e.first < 0 || e.first >= num_outputs || e.second < 0 || e.second >= nv) {
      throw InputError(fmt::format("frequency response: entry ({}, {}) outside {} x {}", e.first,
                                   e.second, num_outputs, nv));
    }
  }
  ++entries_calls;
  entry_x_cols.clear();
  for (const auto& e : entries) {
    const int s = measured[e.first];
    const bool needs_x = measured_input[e.first] >= 0 || ycols_of(s) != cols_end(s);
    if (needs_x && x_col_stamp[e.second] != entries_calls) {
      x_col_stamp[e.second] = entries_calls;
      entry_x_cols.push_back(e.second);
    }
  }
}

void ClosedLoopFrequencyResponse::evaluate(int k, std::vector<Eigen::MatrixXcd>& out) {
  Impl& im = *impl_;
  im.controller_pass(frequency_detail::z_of(grid_.at(k), im.arch->sample_time()), k);
  out.resize(im.nm);
  for (int m = 0; m < im.nm; ++m) im.close(m, (*im.plant_grid)[m][k], out[m]);
}

void ClosedLoopFrequencyResponse::evaluate_entries(int k,
                                                   const std::vector<std::pair<int, int>>& entries,
                                                   Eigen::MatrixXcd& out) {
  Impl& im = *impl_;
  im.select_entries(entries);
  im.controller_pass(frequency_detail::z_of(grid_.at(k), im.arch->sample_time()), k);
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
  im.controller_pass(frequency_detail::z_of(w, im.arch->sample_time()), -1);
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
  const cd z = frequency_detail::z_of(grid_.at(k), im.arch->sample_time());
  im.controller_pass(z, k);
  out.resize(im.nm);
  for (int m = 0; m < im.nm; ++m) im.close(m, (*im.plant_grid)[m][k], out[m]);
  im.derivatives(z, k, params, dout);
}

void ClosedLoopFrequencyResponse::evaluate_with_derivatives_at(
    double w, const std::vector<int>& params, std::vector<Eigen::MatrixXcd>& out,
    std::vector<std::vector<Eigen::MatrixXcd>>& dout) {
  Impl& im = *impl_;
  evaluate_at(w, out);  // fills plant_at and the value rows
  im.derivatives(frequency_detail::z_of(w, im.arch->sample_time()), -1, params, dout);
}

}  // namespace aerotune
