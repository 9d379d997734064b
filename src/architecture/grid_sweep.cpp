// The whole-grid sweep of the closed-loop frequency evaluator
// (evaluate_entries_on_grid): kLanes grid points at a time, one lane per
// point. The controller program runs once per group of points instead of
// once per point, the closure's rows, LU and solves run four lanes per
// vector, and each lane's arithmetic is that of the point-by-point path
// (controller_pass, factor, close_entries) in its order: the same bits.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"
#include "kernels/complex_arithmetic.hpp"
#include "architecture/frequency_evaluator_impl.hpp"
#include "kernels/instruction_sets.hpp"
#include "kernels/lanes.hpp"

// GCC notes at each lane helper's call that a 32-byte vector would be
// returned differently without AVX: none is, the helpers are always inlined.
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace aerotune {

using cd = std::complex<double>;
using kernels::complex_mul;

void ClosedLoopFrequencyResponse::Impl::prepare_sweep() {
  if (sweep.ready) return;
  Sweep& sw = sweep;
  sw.entry_of.assign(static_cast<std::size_t>(ns) * width, -1);
  for (int s = 0; s < ns; ++s) {
    for (int e = col_begin[s]; e < col_begin[s + 1]; ++e) {
      sw.entry_of[static_cast<std::size_t>(s) * width + cols[e]] = e;
    }
  }
  sw.op_begin.assign(1, 0);
  sw.injection_entry.clear();
  // -1: an input of a step compile() left out (its signal stays zero).
  sw.step_of_input.assign(input_signal.size(), -1);
  for (std::size_t q = 0; q < steps.size(); ++q) {
    const Step& st = steps[q];
    const int inj = injection[st.signal];
    sw.injection_entry.push_back(
        inj >= 0 ? sw.entry_of[static_cast<std::size_t>(st.signal) * width + inj] : -1);
    for (int k = st.first_input; k < st.first_input + st.num_inputs; ++k) {
      sw.step_of_input[k] = static_cast<int>(q);
    }
  }
  for (std::size_t k = 0; k < input_signal.size(); ++k) {
    if (sw.step_of_input[k] >= 0) {
      const int in = input_signal[k];
      const int s = steps[sw.step_of_input[k]].signal;
      for (int e = col_begin[in]; e < col_begin[in + 1]; ++e) {
        sw.ops.emplace_back(e, sw.entry_of[static_cast<std::size_t>(s) * width + cols[e]]);
      }
    }
    sw.op_begin.push_back(static_cast<int>(sw.ops.size()));
  }
  // The source rows never change: their lanes once.
  sw.re.assign(cols.size() * kLanes, 0.0);
  sw.im.assign(cols.size() * kLanes, 0.0);
  for (int s = 0; s < ns; ++s) {
    for (int e = col_begin[s]; e < col_begin[s + 1]; ++e) {
      const cd v = row(s)[cols[e]];
      for (int l = 0; l < kLanes; ++l) {
        sw.re[static_cast<std::size_t>(e) * kLanes + l] = v.real();
        sw.im[static_cast<std::size_t>(e) * kLanes + l] = v.imag();
      }
    }
  }
  sw.g_re.assign(input_signal.size() * kLanes, 0.0);
  sw.g_im.assign(input_signal.size() * kLanes, 0.0);
  sw.q_re.assign(input_signal.size(), nullptr);
  sw.q_im.assign(input_signal.size(), nullptr);
  sw.q_zero.assign(input_signal.size(), 0);
  sw.fixed_revision.assign(input_signal.size(), 0);
  sw.fixed_re.assign(input_signal.size(), {});
  sw.fixed_im.assign(input_signal.size(), {});
  sw.fixed_zero.assign(input_signal.size(), {});
  sw.m_re.assign(static_cast<std::size_t>(nu) * nu * kLanes, 0.0);
  sw.m_im.assign(static_cast<std::size_t>(nu) * nu * kLanes, 0.0);
  sw.pivot_rows.assign(static_cast<std::size_t>(nu) * kLanes, 0.0);
  sw.inverse_re.assign(static_cast<std::size_t>(nu) * kLanes, 0.0);
  sw.inverse_im.assign(static_cast<std::size_t>(nu) * kLanes, 0.0);
  sw.x_re.assign(static_cast<std::size_t>(nu) * nv * kLanes, 0.0);
  sw.x_im.assign(static_cast<std::size_t>(nu) * nv * kLanes, 0.0);
  // Whole chunks: the lanes past the grid's end repeat its last point.
  sw.padded_size = (grid_size + kLanes - 1) / kLanes * kLanes;
  const std::size_t nk = sw.padded_size;
  sw.p_re.assign(static_cast<std::size_t>(nm) * ny * nu * nk, 0.0);
  sw.p_im.assign(sw.p_re.size(), 0.0);
  for (int m = 0; m < nm; ++m) {
    for (std::size_t k = 0; k < nk; ++k) {
      const Eigen::MatrixXcd& p = (*plant_grid)[m][std::min(k, grid_size - 1)];
      for (int t = 0; t < ny; ++t) {
        for (int j = 0; j < nu; ++j) {
          const std::size_t at = ((static_cast<std::size_t>(m) * ny + t) * nu + j) * nk + k;
          sw.p_re[at] = p(t, j).real();
          sw.p_im[at] = p(t, j).imag();
        }
      }
    }
  }
  const int nb = static_cast<int>(arch->diagram().blocks.size());
  sw.constant.assign(nb, nullptr);
  sw.cached.assign(nb, 0);
  sw.tuned_re.assign(nb, {});
  sw.tuned_im.assign(nb, {});
  sw.ready = true;
}

namespace {

// d += g s on every lane: complex_mul, then std::complex's +=.
AEROTUNE_CLONE_INLINE void multiply_add_lanes(const double* gr, const double* gi, const double* sr,
                                              const double* si, double* dr, double* di) {
  using namespace kernels::lanes;
  for (int g = 0; g < kernels::kLanes; g += 4) {
    const Complex4 t = mul(load(gr + g, gi + g), load(sr + g, si + g));
    store(dr + g, di + g, add(load(dr + g, di + g), t));
  }
}

}  // namespace

// Step input q's coefficient at every grid point, from its fixed block's
// grid cache (filled where empty), and its zero kind per chunk.
void ClosedLoopFrequencyResponse::Impl::sweep_fixed_coefficients(const std::vector<double>& grid,
                                                                 std::size_t q) {
  Sweep& sw = sweep;
  const Step& st = steps[sw.step_of_input[q]];
  const std::size_t chunks = sw.padded_size / kLanes;
  const double ts = arch->sample_time();
  auto& re = sw.fixed_re[q];
  auto& im = sw.fixed_im[q];
  re.resize(sw.padded_size);
  im.resize(sw.padded_size);
  for (std::size_t k = 0; k < sw.padded_size; ++k) {
    const std::size_t at = std::min(k, grid_size - 1);
    const cd v = (*cached_response(st.block, frequency_detail::z_of(grid[at], ts),
                                   static_cast<int>(at)))(st.port, input_port[q]);
    re[k] = v.real();
    im[k] = v.imag();
  }
  sw.fixed_zero[q].resize(chunks);
  for (std::size_t c = 0; c < chunks; ++c) {
    sw.fixed_zero[q][c] = zero_kind(re.data() + c * kLanes, im.data() + c * kLanes);
  }
  sw.fixed_revision[q] = arch->diagram().blocks[st.block].block->revision();
}

AEROTUNE_VECTOR_CLONES void ClosedLoopFrequencyResponse::Impl::sweep_controller(
    const std::vector<double>& grid, int k0) {
  Sweep& sw = sweep;
  const std::size_t nk = grid_size;
  const auto& blocks = arch->diagram().blocks;
  const double ts = arch->sample_time();
  double z_re[kLanes], z_im[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    // Lanes past the grid's end repeat its last point (and are not read).
    const std::size_t k = std::min(static_cast<std::size_t>(k0 + l), nk - 1);
    const cd z = frequency_detail::z_of(grid[k], ts);
    z_re[l] = z.real();
    z_im[l] = z.imag();
  }
  // Block responses, as block_responses() point by point: a stateless
  // block's constant one, a fixed block's from the grid cache, a tuned
  // block's computed at each lane.
  for (int b : active_blocks) {
    sw.constant[b] = blocks[b].block->constant_response();
    sw.cached[b] = sw.constant[b] == nullptr && grid_cache_of(b) != nullptr;
    if (sw.constant[b] != nullptr || sw.cached[b]) continue;
    const Block& block = *blocks[b].block;
    const std::size_t size = block.outputs().size() * block.inputs().size() * kLanes;
    if (sw.tuned_re[b].size() != size) {
      sw.tuned_re[b].resize(size);
      sw.tuned_im[b].resize(size);
    }
    block.frequency_response_lanes(z_re, z_im, kLanes, sw.tuned_re[b].data(),
                                   sw.tuned_im[b].data());
  }
  const std::size_t chunk = static_cast<std::size_t>(k0 / kLanes);
  for (std::size_t q = 0; q < input_signal.size(); ++q) {
    if (sw.step_of_input[q] < 0) continue;  // no step reads it
    const Step& st = steps[sw.step_of_input[q]];
    const Block& block = *blocks[st.block].block;
    if (sw.constant[st.block] != nullptr) {
      const cd v = (*sw.constant[st.block])(st.port, input_port[q]);
      double* gr = sw.g_re.data() + q * kLanes;
      double* gi = sw.g_im.data() + q * kLanes;
      std::fill_n(gr, kLanes, v.real());
      std::fill_n(gi, kLanes, v.imag());
      sw.q_re[q] = gr;
      sw.q_im[q] = gi;
      sw.q_zero[q] = v == 0.0 ? 2 : 0;
      continue;
    }
    if (sw.cached[st.block]) {  // a fixed block
      if (sw.fixed_revision[q] != block.revision()) sweep_fixed_coefficients(grid, q);
      sw.q_re[q] = sw.fixed_re[q].data() + k0;
      sw.q_im[q] = sw.fixed_im[q].data() + k0;
      sw.q_zero[q] = sw.fixed_zero[q][chunk];
      continue;
    }
    // Tuned: the lanes frequency_response_lanes wrote.
    const std::size_t at =
        (st.port * block.inputs().size() + static_cast<std::size_t>(input_port[q])) * kLanes;
    const double* gr = sw.tuned_re[st.block].data() + at;
    const double* gi = sw.tuned_im[st.block].data() + at;
    sw.q_re[q] = gr;
    sw.q_im[q] = gi;
    sw.q_zero[q] = zero_kind(gr, gi);
  }
  double* re = sw.re.data();
  double* im = sw.im.data();
  for (std::size_t q = 0; q < steps.size(); ++q) {
    const Step& st = steps[q];
    const int s = st.signal;
    for (int e = col_begin[s]; e < col_begin[s + 1]; ++e) {
      std::fill_n(re + static_cast<std::size_t>(e) * kLanes, kLanes, 0.0);
      std::fill_n(im + static_cast<std::size_t>(e) * kLanes, kLanes, 0.0);
    }
    for (int k = st.first_input; k < st.first_input + st.num_inputs; ++k) {
      if (sw.q_zero[k] == 2) continue;
      const double* gr = sw.q_re[k];
      const double* gi = sw.q_im[k];
      for (int o = sw.op_begin[k]; o < sw.op_begin[k + 1]; ++o) {
        const std::size_t src = static_cast<std::size_t>(sw.ops[o].first) * kLanes;
        const std::size_t dst = static_cast<std::size_t>(sw.ops[o].second) * kLanes;
        if (sw.q_zero[k] == 0) {
          multiply_add_lanes(gr, gi, re + src, im + src, re + dst, im + dst);
          continue;
        }
        for (int l = 0; l < kLanes; ++l) {  // a zero coefficient adds nothing, as in controller_pass
          if (gr[l] == 0.0 && gi[l] == 0.0) continue;
          const cd t = complex_mul(cd(gr[l], gi[l]), cd(re[src + l], im[src + l]));
          re[dst + l] += t.real();
          im[dst + l] += t.imag();
        }
      }
    }
    const int inj = sw.injection_entry[q];
    if (inj >= 0) {
      for (int l = 0; l < kLanes; ++l) re[static_cast<std::size_t>(inj) * kLanes + l] += 1.0;
    }
  }
}

// M = I - U_y P of model m at every lane, as closure_row.
AEROTUNE_VECTOR_CLONES void ClosedLoopFrequencyResponse::Impl::sweep_closure(int m, int k0) {
  Sweep& sw = sweep;
  const std::size_t nk = sw.padded_size;
  const auto& u_sig = arch->plant_input_signals();
  for (int i = 0; i < nu; ++i) {
    const int s = u_sig[i];
    for (int j = 0; j < nu; ++j) {
      double* mr = sw.m_re.data() + (static_cast<std::size_t>(i) * nu + j) * kLanes;
      double* mi = sw.m_im.data() + (static_cast<std::size_t>(i) * nu + j) * kLanes;
      std::fill_n(mr, kLanes, i == j ? 1.0 : 0.0);
      std::fill_n(mi, kLanes, 0.0);
      for (int e = col_y[s]; e < col_begin[s + 1]; ++e) {
        const int t = cols[e] - nv;
        const std::size_t at = ((static_cast<std::size_t>(m) * ny + t) * nu + j) * nk;
        const double* rr = sw.re.data() + static_cast<std::size_t>(e) * kLanes;
        const double* ri = sw.im.data() + static_cast<std::size_t>(e) * kLanes;
        const double* qr = sw.p_re.data() + at + k0;
        const double* qi = sw.p_im.data() + at + k0;
        for (int l = 0; l < kLanes; ++l) {
          const double tr = rr[l] * qr[l] - ri[l] * qi[l];
          const double ti = rr[l] * qi[l] + ri[l] * qr[l];
          mr[l] -= tr;
          mi[l] -= ti;
        }
      }
    }
  }
}

// X's columns entry_x_cols: M^-1 times U_v's, on every lane (sweep_closure ran).
void ClosedLoopFrequencyResponse::Impl::sweep_solve() {
  Sweep& sw = sweep;
  kernels::lu_factor_lanes(nu, sw.m_re.data(), sw.m_im.data(), sw.pivot_rows.data(),
                              sw.inverse_re.data(), sw.inverse_im.data());
  const auto& u_sig = arch->plant_input_signals();
  for (int c : entry_x_cols) {
    double* xr = sw.x_re.data() + static_cast<std::size_t>(c) * nu * kLanes;
    double* xi = sw.x_im.data() + static_cast<std::size_t>(c) * nu * kLanes;
    for (int i = 0; i < nu; ++i) {  // U_v's column c
      const int e = sw.entry_of[static_cast<std::size_t>(u_sig[i]) * width + c];
      double* dr = xr + static_cast<std::size_t>(i) * kLanes;
      double* di = xi + static_cast<std::size_t>(i) * kLanes;
      if (e < 0) {
        std::fill_n(dr, kLanes, 0.0);
        std::fill_n(di, kLanes, 0.0);
      } else {
        std::copy_n(sw.re.data() + static_cast<std::size_t>(e) * kLanes, kLanes, dr);
        std::copy_n(sw.im.data() + static_cast<std::size_t>(e) * kLanes, kLanes, di);
      }
    }
    kernels::lu_solve_lanes(nu, sw.m_re.data(), sw.m_im.data(), sw.pivot_rows.data(),
                               sw.inverse_re.data(), sw.inverse_im.data(), xr, xi);
  }
}

// Lane l's entries of model m, as factor() and close_entries() at grid
// point k (sweep_closure and sweep_solve ran), into row k of the sweep's
// output.
void ClosedLoopFrequencyResponse::Impl::sweep_entries(
    int m, int l, int k, const std::vector<std::pair<int, int>>& entries, Eigen::MatrixXcd& out) {
  const Eigen::MatrixXcd& p = (*plant_grid)[m][static_cast<std::size_t>(k)];
  const auto x = [&](int j, int c) {
    const std::size_t at = (static_cast<std::size_t>(c) * nu + j) * kLanes + l;
    return cd(sweep.x_re[at], sweep.x_im[at]);
  };
  ++entries_calls;
  const Eigen::Index col = static_cast<Eigen::Index>(m) * static_cast<Eigen::Index>(entries.size());
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const int o = entries[e].first, i = entries[e].second;
    const int t = measured_input[o];
    if (t >= 0) {
      out(k, col + static_cast<Eigen::Index>(e)) = x(t, i);
      continue;
    }
    const int s = measured[o];
    if (ycols_of(s) == cols_end(s)) {
      out(k, col + static_cast<Eigen::Index>(e)) = sweep_value(s, i, l);
      continue;
    }
    if (w_stamp[o] != entries_calls) {
      for (int j = 0; j < nu; ++j) {
        cd w(0.0);
        for (const int* c = ycols_of(s); c != cols_end(s); ++c) {
          w += complex_mul(sweep_value(s, *c, l), p(*c - nv, j));
        }
        w_rows(o, j) = w;
      }
      w_stamp[o] = entries_calls;
    }
    cd sum = sweep_value(s, i, l);
    for (int j = 0; j < nu; ++j) sum += complex_mul(w_rows(o, j), x(j, i));
    out(k, col + static_cast<Eigen::Index>(e)) = sum;
  }
}

void ClosedLoopFrequencyResponse::evaluate_entries_on_grid(
    const std::vector<std::pair<int, int>>& entries, Eigen::MatrixXcd& out) {
  Impl& im = *impl_;
  im.select_entries(entries);
  const int nk = static_cast<int>(grid_.size());
  const auto ne = static_cast<Eigen::Index>(entries.size());
  out.resize(nk, ne * im.nm);
  if (im.nu > kernels::kMaxLaneSize) {
    Eigen::MatrixXcd point;
    for (int k = 0; k < nk; ++k) {
      evaluate_entries(k, entries, point);
      for (int m = 0; m < im.nm; ++m) out.row(k).segment(m * ne, ne) = point.col(m).transpose();
    }
    return;
  }
  im.prepare_sweep();
  for (int k0 = 0; k0 < nk; k0 += Impl::kLanes) {
    im.sweep_controller(grid_, k0);
    const int lanes = std::min(Impl::kLanes, nk - k0);
    for (int m = 0; m < im.nm; ++m) {
      im.sweep_closure(m, k0);
      if (!im.entry_x_cols.empty()) im.sweep_solve();
      for (int l = 0; l < lanes; ++l) im.sweep_entries(m, l, k0 + l, entries, out);
    }
  }
}

}  // namespace aerotune
