// The closed-loop frequency evaluator, point by point. With the loop cut at
// the plant, the controller program (controller_program.hpp) gives every
// signal as a row over the sources [v; y], the plant inputs as
// u = U_v v + U_y y; closing the plant y = P u gives
//   u = (I - U_y P)^-1 U_v v = X v,   any signal m = R_mv v + R_my P X v.
// Here: the program's pass at one point (controller_pass), the closure
// M = I - U_y P with its small LU (factor, close), and the derivatives of
// both in forward mode (derivative_pass, close_derivative). The whole-grid
// sweep (grid_sweep.hpp) runs the same program and closure on lanes of
// grid points, with the same bits.
#include "aerotune/architecture/frequency_evaluator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "architecture/block_responses.hpp"
#include "architecture/controller_program.hpp"
#include "architecture/entry_closure.hpp"
#include "architecture/grid_sweep.hpp"
#include "architecture/plant_responses.hpp"
#include "kernels/complex_arithmetic.hpp"
#include "kernels/instruction_sets.hpp"
#include "kernels/small_lu.hpp"

namespace aerotune {

using cd = std::complex<double>;
using kernels::complex_mul;
using frequency_detail::BlockResponses;
using frequency_detail::ControllerProgram;
using frequency_detail::EntryClosure;
using frequency_detail::GridSweep;
using frequency_detail::PlantResponses;
using frequency_detail::z_of;

namespace {

// Signal indices of the injected inputs; InputError for an unknown name or
// one named twice.
std::vector<int> injected_signals(const Architecture& arch, const std::vector<std::string>& inputs) {
  std::vector<int> signals;
  for (const auto& name : inputs) {
    const int s = arch.signal_index(name);
    if (std::find(signals.begin(), signals.end(), s) != signals.end()) {
      throw InputError(fmt::format("frequency response: input '{}' named twice", name));
    }
    signals.push_back(s);
  }
  return signals;
}

std::vector<int> measured_signals(const Architecture& arch, const std::vector<std::string>& outputs) {
  std::vector<int> signals;
  for (const auto& name : outputs) signals.push_back(arch.signal_index(name));
  return signals;
}

std::vector<double> checked_grid(const Architecture& arch, std::vector<double> grid) {
  const double nyquist = kPi / arch.sample_time();
  for (double w : grid) {
    if (!(w > 0.0) || !(w < nyquist)) {
      throw InputError(fmt::format("frequency grid: {} rad/s is outside (0, Nyquist = {} rad/s)", w,
                                   nyquist));
    }
  }
  return grid;
}

int checked_model(const Architecture& arch, int model) {
  if (model < 0 || model >= arch.num_models()) {
    throw InputError(fmt::format("frequency response: model index {} out of range (the loop has {})",
                                 model, arch.num_models()));
  }
  return model;
}

// `model` of an evaluator of `only_model` (-1: every model).
int checked_source_model(const Architecture& arch, int only_model, int model) {
  checked_model(arch, model);
  if (only_model >= 0 && model != only_model) {
    throw InputError(fmt::format("frequency evaluator: model {} is not the source's (it evaluates model {})",
                                 model, only_model));
  }
  return model;
}

std::vector<int> evaluated_models(const Architecture& arch, int only_model) {
  if (only_model >= 0) return {only_model};
  std::vector<int> all(arch.num_models());
  for (int m = 0; m < arch.num_models(); ++m) all[m] = m;
  return all;
}

// Row i of M = I - U_y P (column-major, leading dimension nu) from the y
// entries [e0, e1) of plant input i's row (values v, columns col) against
// the rows of P (pp[t + j ny] = P(t, j)). Each entry sums over the row's
// y columns in order. With the size a compile-time constant (N > 0) the y
// columns go outer, so that one coefficient meets the whole row of P with
// the sums held in registers; otherwise entry by entry. The same sums
// either way.
template <int N>
void closure_row(const cd* v, const int* col, int e0, int e1, const cd* pp, int nv, int ny, int i,
                 cd* mm, int size = N) {
  if constexpr (N > 0) {
    cd sum[N];
    for (int j = 0; j < N; ++j) sum[j] = i == j ? cd(1.0) : cd(0.0);
    for (int e = e0; e < e1; ++e) {
      const cd rc = v[e];
      const cd* pt = pp + (col[e] - nv);
      for (int j = 0; j < N; ++j) sum[j] -= complex_mul(rc, pt[static_cast<std::ptrdiff_t>(j) * ny]);
    }
    for (int j = 0; j < N; ++j) mm[i + j * N] = sum[j];
  } else {
    for (int j = 0; j < size; ++j) {
      const cd* pj = pp + static_cast<std::ptrdiff_t>(j) * ny;
      cd sum = i == j ? cd(1.0) : cd(0.0);
      for (int e = e0; e < e1; ++e) sum -= complex_mul(v[e], pj[col[e] - nv]);
      mm[i + j * size] = sum;
    }
  }
}

}  // namespace

struct ClosedLoopFrequencyResponse::Impl {
  Impl(const Architecture& architecture, const std::vector<std::string>& inputs,
       const std::vector<std::string>& outputs, std::vector<double> grid_rad_s,
       const Impl* plant_source, int only_model, bool same_grid);

  const Architecture& arch;
  const std::vector<double> grid;
  int only_model;  // the architecture's model that is model 0, or -1: all models
  ControllerProgram program;
  PlantResponses plant;
  BlockResponses blocks;
  EntryClosure closure;
  std::unique_ptr<GridSweep> sweep;  // built on the first whole-grid request
  int nm() const { return plant.num_models(); }

  // The point path's state: each block's response at the current point;
  // the rows' values and their derivative with respect to one parameter,
  // per pattern entry (derivative rows outside the last pass's steps are
  // zero); per signal, whether the last derivative pass wrote its row.
  std::vector<const Eigen::MatrixXcd*> gp;
  std::vector<cd> v, dv;
  std::vector<char> dhot;
  const std::vector<int>* dirty = nullptr;  // steps the last derivative pass wrote
  Eigen::MatrixXcd dg, u_rows, dx, dy, tmp;
  // Per model: the closure's factorisation, X and Y = P X, kept for the
  // derivative passes.
  std::vector<kernels::SmallLu> lu;
  std::vector<Eigen::MatrixXcd> x_mat, y_mat;
  std::vector<int> all_x_cols;  // 0 .. nv-1
  const std::vector<Eigen::MatrixXcd>* plant_at = nullptr;  // the last evaluate_at's

  // Signal s's value (derivative) at source column c: zero outside its pattern.
  cd value(int s, int c) const {
    const int e = program.entry(s, c);
    return e >= 0 ? v[e] : cd(0.0);
  }
  cd derivative(int s, int c) const {
    const int e = program.entry(s, c);
    return e >= 0 ? dv[e] : cd(0.0);
  }
  const Eigen::MatrixXcd& plant_of(int m, int k) const {
    static const Eigen::MatrixXcd kNone;  // outputs that see no plant read none
    if (k >= 0) return plant.on_grid(m, static_cast<std::size_t>(k));
    return plant_at != nullptr ? (*plant_at)[m] : kNone;
  }

  void controller_pass(cd z, int k);  // k: grid index, or -1 off the grid
  void derivative_pass(cd z, int param);
  void derivatives(cd z, int k, const std::vector<int>& params,
                   std::vector<std::vector<Eigen::MatrixXcd>>& dout);
  void factor(int m, const Eigen::MatrixXcd& p, const int* x_cols, int num_x_cols);
  void close(int m, const Eigen::MatrixXcd& p, Eigen::MatrixXcd& out);
  void close_derivative(int m, const Eigen::MatrixXcd& p, Eigen::MatrixXcd& dout);
  cd paired_dot(const std::vector<cd>& r, int s, const Eigen::MatrixXcd& a, int c) const;
  void close_entries(int m, const Eigen::MatrixXcd& p,
                     const std::vector<std::pair<int, int>>& entries, Eigen::MatrixXcd& out);
};

ClosedLoopFrequencyResponse::Impl::Impl(const Architecture& architecture,
                                        const std::vector<std::string>& inputs,
                                        const std::vector<std::string>& outputs,
                                        std::vector<double> grid_rad_s,
                                        const Impl* plant_source, int only, bool same_grid)
    : arch(architecture),
      grid(checked_grid(architecture, std::move(grid_rad_s))),
      only_model(only),
      program(architecture, injected_signals(architecture, inputs),
              measured_signals(architecture, outputs)),
      plant(plant_source == nullptr
                ? PlantResponses(architecture, evaluated_models(architecture, only), grid)
            : same_grid ? PlantResponses(plant_source->plant)
                        : PlantResponses(plant_source->plant,
                                         plant_source->only_model < 0 ? only : 0, grid)),
      blocks(architecture, grid.size()),
      closure(program) {
  const int nu = program.nu, nv = program.nv, ny = program.ny;
  gp.assign(architecture.diagram().blocks.size(), nullptr);
  v.assign(static_cast<std::size_t>(program.num_entries()), cd(0.0));
  dv.assign(v.size(), cd(0.0));
  for (const auto& [e, value] : program.source_entries) v[e] = value;  // the source rows never change
  dhot.assign(program.num_signals, 0);
  u_rows.resize(nu, nv);
  tmp.resize(nu, nv);
  dx.resize(nu, nv);
  dy.setZero(ny, nv);
  lu.resize(nm());
  x_mat.assign(nm(), Eigen::MatrixXcd::Zero(nu, nv));
  y_mat.assign(nm(), Eigen::MatrixXcd::Zero(ny, nv));
  for (int c = 0; c < nv; ++c) all_x_cols.push_back(c);
}

AEROTUNE_VECTOR_CLONES void ClosedLoopFrequencyResponse::Impl::controller_pass(cd z, int k) {
  const ControllerProgram& pr = program;
  for (int b : pr.active_blocks) gp[b] = &blocks.response(b, z, k);
  for (const auto& st : pr.steps) {
    for (int e = pr.begin(st.signal); e < pr.end(st.signal); ++e) v[e] = 0.0;
    const Eigen::MatrixXcd& gb = *gp[st.block];
    for (int q = st.first_input; q < st.first_input + st.num_inputs; ++q) {
      const auto& in = pr.inputs[q];
      const cd gij = gb(st.port, in.input_port);
      if (gij == 0.0) continue;
      for (int o = in.first_op; o < in.first_op + in.num_ops; ++o) {
        v[pr.ops[o].second] += complex_mul(gij, v[pr.ops[o].first]);
      }
    }
    if (st.injection_entry >= 0) v[st.injection_entry] += 1.0;
  }
}

void ClosedLoopFrequencyResponse::Impl::derivative_pass(cd z, int param) {
  // Forward mode: the derivative row of each controller output, given the
  // value rows. Only the steps downstream of the parameter's block can be
  // nonzero; the rest of dv stays zero.
  const ControllerProgram& pr = program;
  const ParameterRef& ref = arch.parameter_ref(param);
  arch.diagram().blocks[ref.block].block->frequency_response_derivative(z, ref.local, dg);
  if (dirty != nullptr) {
    for (int q : *dirty) {
      const int s = pr.steps[q].signal;
      for (int e = pr.begin(s); e < pr.end(s); ++e) dv[e] = 0.0;
      dhot[s] = 0;
    }
  }
  const std::vector<int>& todo = pr.affected[ref.block];
  for (int q : todo) {
    const auto& st = pr.steps[q];
    const Eigen::MatrixXcd& gb = *gp[st.block];
    const bool own = st.block == ref.block;
    for (int i = st.first_input; i < st.first_input + st.num_inputs; ++i) {
      const auto& in = pr.inputs[i];
      const cd gij = gb(st.port, in.input_port);
      if (gij != 0.0 && dhot[in.signal]) {
        for (int o = in.first_op; o < in.first_op + in.num_ops; ++o) {
          dv[pr.ops[o].second] += complex_mul(gij, dv[pr.ops[o].first]);
        }
      }
      if (own) {
        const cd dgij = dg(st.port, in.input_port);
        if (dgij != 0.0) {
          for (int o = in.first_op; o < in.first_op + in.num_ops; ++o) {
            dv[pr.ops[o].second] += complex_mul(dgij, v[pr.ops[o].first]);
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
  dout.resize(nm());
  for (int m = 0; m < nm(); ++m) dout[m].resize(params.size());
  for (std::size_t j = 0; j < params.size(); ++j) {
    if (program.affected[arch.parameter_ref(params[j]).block].empty()) {
      for (int m = 0; m < nm(); ++m) {
        dout[m][j].setZero(static_cast<Eigen::Index>(program.measured.size()), program.nv);
      }
      continue;
    }
    derivative_pass(z, params[j]);
    for (int m = 0; m < nm(); ++m) close_derivative(m, plant_of(m, k), dout[m][j]);
  }
}

// M = I - U_y P for one model, its factorisation and the columns `x_cols`
// of X = M^-1 U_v. Plain loops over the rows' patterns: Eigen's product
// dispatch costs more than the arithmetic at these sizes.
void ClosedLoopFrequencyResponse::Impl::factor(int m, const Eigen::MatrixXcd& p,
                                               const int* x_cols, int num_x_cols) {
  const ControllerProgram& pr = program;
  const int nu = pr.nu;
  const cd* pp = p.data();    // pp[t + j ny] = P(t, j)
  cd* mm = lu[m].matrix(nu);  // factored in place
  cd* ur = u_rows.data();
  for (int i = 0; i < nu; ++i) {
    const int s = pr.plant_input_signal[i];
    if (nu == 4) {
      closure_row<4>(v.data(), pr.column.data(), pr.y_begin[s], pr.end(s), pp, pr.nv, pr.ny, i, mm);
    } else {
      closure_row<0>(v.data(), pr.column.data(), pr.y_begin[s], pr.end(s), pp, pr.nv, pr.ny, i, mm,
                     nu);
    }
    // Only the columns of U_v that are solved for.
    for (int q = 0; q < num_x_cols; ++q) ur[i + x_cols[q] * nu] = value(s, x_cols[q]);
  }
  lu[m].factor();
  lu[m].solve_columns(u_rows, x_cols, num_x_cols, x_mat[m]);
}

// Closure for one model with plant response p (ny x nu):
// u = (I - U_y P)^-1 U_v v;  out = R_mv + R_my P X.
void ClosedLoopFrequencyResponse::Impl::close(int m, const Eigen::MatrixXcd& p,
                                              Eigen::MatrixXcd& out) {
  const ControllerProgram& pr = program;
  const int nv = pr.nv;
  out.resize(static_cast<Eigen::Index>(pr.measured.size()), nv);
  if (!pr.outputs_see_plant) {
    for (std::size_t k = 0; k < pr.measured.size(); ++k) {
      for (int c = 0; c < nv; ++c) out(static_cast<Eigen::Index>(k), c) = value(pr.measured[k], c);
    }
    return;
  }
  factor(m, p, all_x_cols.data(), nv);
  const Eigen::MatrixXcd& x = x_mat[m];
  Eigen::MatrixXcd& y = y_mat[m];
  y.resize(pr.ny, nv);
  for (int c = 0; c < nv; ++c) {
    for (int t : pr.y_used) {
      cd sum(0.0);
      for (int j = 0; j < pr.nu; ++j) sum += complex_mul(p(t, j), x(j, c));
      y(t, c) = sum;
    }
  }
  for (std::size_t k = 0; k < pr.measured.size(); ++k) {
    const int s = pr.measured[k];
    for (int c = 0; c < nv; ++c) {
      cd sum = value(s, c);
      for (int e = pr.y_begin[s]; e < pr.end(s); ++e) {
        sum += complex_mul(v[e], y(pr.column[e] - nv, c));
      }
      out(static_cast<Eigen::Index>(k), c) = sum;
    }
  }
}

// Derivative of the closure, after close() for the same model (lu, x_mat,
// y_mat valid) and derivative_pass() (dv valid):
// dX = M^-1 (dU_v + dU_y P X),  dout = dR_mv + dR_my Y + R_my P dX.
// Rows the pass did not write are zero and skipped.
void ClosedLoopFrequencyResponse::Impl::close_derivative(int m, const Eigen::MatrixXcd& p,
                                                         Eigen::MatrixXcd& dout) {
  const ControllerProgram& pr = program;
  const int nv = pr.nv;
  dout.resize(static_cast<Eigen::Index>(pr.measured.size()), nv);
  if (!pr.outputs_see_plant) {  // R_my = 0, hence dR_my = 0: dout = dR_mv
    for (std::size_t k = 0; k < pr.measured.size(); ++k) {
      for (int c = 0; c < nv; ++c) {
        dout(static_cast<Eigen::Index>(k), c) = derivative(pr.measured[k], c);
      }
    }
    return;
  }
  const Eigen::MatrixXcd& y = y_mat[m];
  bool any = false;
  for (int i = 0; i < pr.nu; ++i) {
    const int s = pr.plant_input_signal[i];
    if (!dhot[s]) {
      for (int c = 0; c < nv; ++c) tmp(i, c) = 0.0;
      continue;
    }
    any = true;
    for (int c = 0; c < nv; ++c) {
      cd sum(0.0);
      for (int e = pr.y_begin[s]; e < pr.end(s); ++e) {
        sum += complex_mul(dv[e], y(pr.column[e] - nv, c));
      }
      tmp(i, c) = sum + derivative(s, c);
    }
  }
  if (any) {
    lu[m].solve(tmp, dx);
    for (int c = 0; c < nv; ++c) {
      for (int t : pr.y_measured) {
        cd sum(0.0);
        for (int j = 0; j < pr.nu; ++j) sum += complex_mul(p(t, j), dx(j, c));
        dy(t, c) = sum;
      }
    }
  }
  for (std::size_t k = 0; k < pr.measured.size(); ++k) {
    const int s = pr.measured[k];
    const bool hot = dhot[s] != 0;
    cd* o = &dout(static_cast<Eigen::Index>(k), 0);
    const Eigen::Index stride = dout.rows();
    for (int c = 0; c < nv; ++c) {
      cd sum = hot ? derivative(s, c) : cd(0.0);
      if (hot) sum += paired_dot(dv, s, y, c);
      if (any) sum += paired_dot(v, s, dy, c);
      o[c * stride] = sum;
    }
  }
}

// sum_t r(s, y_t) a(t, c) over the y columns of signal s's pattern, summed
// in the order of Eigen's vectorised inner product (the even and the odd
// terms apart, then the last of an odd count), so that the derivative is
// that of a dense product bit for bit.
cd ClosedLoopFrequencyResponse::Impl::paired_dot(const std::vector<cd>& r, int s,
                                                 const Eigen::MatrixXcd& a, int c) const {
  const ControllerProgram& pr = program;
  const int paired = pr.ny & ~1;
  cd even(0.0), odd(0.0), last(0.0);
  for (int e = pr.y_begin[s]; e < pr.end(s); ++e) {
    const int i = pr.column[e] - pr.nv;
    const cd term = complex_mul(r[e], a(i, c));
    if (i >= paired) {
      last = term;
    } else if (i % 2 == 0) {
      even += term;
    } else {
      odd += term;
    }
  }
  cd sum = even + odd;
  if (pr.ny % 2 == 1) sum += last;
  return sum;
}

// The requested entries of model m at the current point: the columns of X
// they read, then EntryClosure.
void ClosedLoopFrequencyResponse::Impl::close_entries(
    int m, const Eigen::MatrixXcd& p, const std::vector<std::pair<int, int>>& entries,
    Eigen::MatrixXcd& out) {
  const std::vector<int>& x_cols = closure.x_columns();
  if (!x_cols.empty()) factor(m, p, x_cols.data(), static_cast<int>(x_cols.size()));
  const Eigen::MatrixXcd& x = x_mat[m];
  closure.close(
      p, entries, [this](int e) { return v[e]; }, [&x](int j, int i) { return x(j, i); },
      [&out, m](std::size_t e, cd value) { out(static_cast<Eigen::Index>(e), m) = value; });
}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(const Architecture& architecture,
                                                         std::vector<std::string> inputs,
                                                         std::vector<std::string> outputs,
                                                         std::vector<double> grid_rad_s)
    : ClosedLoopFrequencyResponse(architecture, std::move(inputs), std::move(outputs),
                                  std::move(grid_rad_s), nullptr, -1, false) {}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(const Architecture& architecture,
                                                         int model, std::vector<std::string> inputs,
                                                         std::vector<std::string> outputs,
                                                         std::vector<double> grid_rad_s)
    : ClosedLoopFrequencyResponse(architecture, std::move(inputs), std::move(outputs),
                                  std::move(grid_rad_s), nullptr, checked_model(architecture, model),
                                  false) {}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(
    const ClosedLoopFrequencyResponse& plant_source, std::vector<std::string> inputs,
    std::vector<std::string> outputs)
    : ClosedLoopFrequencyResponse(plant_source.impl_->arch, std::move(inputs), std::move(outputs),
                                  plant_source.impl_->grid, plant_source.impl_.get(),
                                  plant_source.impl_->only_model, true) {}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(
    const ClosedLoopFrequencyResponse& plant_source, int model, std::vector<std::string> inputs,
    std::vector<std::string> outputs, std::vector<double> grid_rad_s)
    : ClosedLoopFrequencyResponse(plant_source.impl_->arch, std::move(inputs), std::move(outputs),
                                  std::move(grid_rad_s), plant_source.impl_.get(),
                                  checked_source_model(plant_source.impl_->arch,
                                                       plant_source.impl_->only_model, model),
                                  false) {}

ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(const Architecture& architecture,
                                                         std::vector<std::string> inputs,
                                                         std::vector<std::string> outputs,
                                                         std::vector<double> grid_rad_s,
                                                         const Impl* plant_source, int only_model,
                                                         bool same_grid)
    : inputs_(std::move(inputs)),
      outputs_(std::move(outputs)),
      impl_(std::make_unique<Impl>(architecture, inputs_, outputs_, std::move(grid_rad_s),
                                   plant_source, only_model, same_grid)) {}

ClosedLoopFrequencyResponse::~ClosedLoopFrequencyResponse() = default;
ClosedLoopFrequencyResponse::ClosedLoopFrequencyResponse(ClosedLoopFrequencyResponse&&) noexcept =
    default;

const std::vector<double>& ClosedLoopFrequencyResponse::grid() const { return impl_->grid; }

int ClosedLoopFrequencyResponse::num_models() const { return impl_->nm(); }

void ClosedLoopFrequencyResponse::evaluate(int k, std::vector<Eigen::MatrixXcd>& out) {
  Impl& im = *impl_;
  im.controller_pass(z_of(im.grid.at(k), im.arch.sample_time()), k);
  out.resize(im.nm());
  for (int m = 0; m < im.nm(); ++m) im.close(m, im.plant_of(m, k), out[m]);
}

void ClosedLoopFrequencyResponse::evaluate_entries(int k,
                                                   const std::vector<std::pair<int, int>>& entries,
                                                   Eigen::MatrixXcd& out) {
  Impl& im = *impl_;
  im.closure.select(entries);
  im.controller_pass(z_of(im.grid.at(k), im.arch.sample_time()), k);
  out.resize(static_cast<Eigen::Index>(entries.size()), im.nm());
  for (int m = 0; m < im.nm(); ++m) im.close_entries(m, im.plant_of(m, k), entries, out);
}

void ClosedLoopFrequencyResponse::evaluate_entries_on_grid(
    const std::vector<std::pair<int, int>>& entries, Eigen::MatrixXcd& out) {
  Impl& im = *impl_;
  im.closure.select(entries);
  const int nk = static_cast<int>(im.grid.size());
  const auto ne = static_cast<Eigen::Index>(entries.size());
  out.resize(nk, ne * im.nm());
  if (!GridSweep::applies(im.program)) {
    Eigen::MatrixXcd point;
    for (int k = 0; k < nk; ++k) {
      evaluate_entries(k, entries, point);
      for (int m = 0; m < im.nm(); ++m) out.row(k).segment(m * ne, ne) = point.col(m).transpose();
    }
    return;
  }
  if (!im.sweep) {
    im.sweep = std::make_unique<GridSweep>(im.arch, im.program, im.plant, im.blocks, im.closure,
                                           im.grid);
  }
  im.sweep->run(entries, out);
}

void ClosedLoopFrequencyResponse::evaluate_at(double w, std::vector<Eigen::MatrixXcd>& out) {
  Impl& im = *impl_;
  im.controller_pass(z_of(w, im.arch.sample_time()), -1);
  out.resize(im.nm());
  // Outputs that see no plant (a controller block's own response) need no
  // plant response: at an off-grid point that is most of the cost.
  im.plant_at = im.program.outputs_see_plant ? &im.plant.at(w) : nullptr;
  for (int m = 0; m < im.nm(); ++m) im.close(m, im.plant_of(m, -1), out[m]);
}

void ClosedLoopFrequencyResponse::evaluate_with_derivatives(
    int k, const std::vector<int>& params, std::vector<Eigen::MatrixXcd>& out,
    std::vector<std::vector<Eigen::MatrixXcd>>& dout) {
  Impl& im = *impl_;
  const cd z = z_of(im.grid.at(k), im.arch.sample_time());
  im.controller_pass(z, k);
  out.resize(im.nm());
  for (int m = 0; m < im.nm(); ++m) im.close(m, im.plant_of(m, k), out[m]);
  im.derivatives(z, k, params, dout);
}

void ClosedLoopFrequencyResponse::evaluate_with_derivatives_at(
    double w, const std::vector<int>& params, std::vector<Eigen::MatrixXcd>& out,
    std::vector<std::vector<Eigen::MatrixXcd>>& dout) {
  Impl& im = *impl_;
  evaluate_at(w, out);  // the value rows and plant_at
  im.derivatives(z_of(w, im.arch.sample_time()), -1, params, dout);
}

}  // namespace aerotune
