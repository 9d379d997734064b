#include "architecture/grid_sweep.hpp"

#include <algorithm>

#include "kernels/complex_arithmetic.hpp"
#include "kernels/instruction_sets.hpp"
#include "kernels/lanes.hpp"

// GCC notes at each lane helper's call that a 32-byte vector would be
// returned differently without AVX: none is, the helpers are always inlined.
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace aerotune::frequency_detail {

using kernels::complex_mul;

GridSweep::GridSweep(const Architecture& architecture, const ControllerProgram& program,
                     const PlantResponses& plant, BlockResponses& blocks, EntryClosure& closure,
                     const std::vector<double>& grid_rad_s)
    : arch_(architecture),
      program_(program),
      plant_(plant),
      blocks_(blocks),
      closure_(closure),
      grid_(grid_rad_s) {
  const ControllerProgram& pr = program_;
  const std::size_t nq = pr.inputs.size();
  step_of_input_.assign(nq, 0);
  for (std::size_t s = 0; s < pr.steps.size(); ++s) {
    const auto& st = pr.steps[s];
    for (int q = st.first_input; q < st.first_input + st.num_inputs; ++q) {
      step_of_input_[q] = static_cast<int>(s);
    }
  }
  // The source rows never change: their lanes once.
  re_.assign(static_cast<std::size_t>(pr.num_entries()) * kLanes, 0.0);
  im_.assign(re_.size(), 0.0);
  for (const auto& [e, v] : pr.source_entries) {
    std::fill_n(re_.data() + static_cast<std::size_t>(e) * kLanes, kLanes, v);
  }
  g_re_.assign(nq * kLanes, 0.0);
  g_im_.assign(nq * kLanes, 0.0);
  q_re_.assign(nq, nullptr);
  q_im_.assign(nq, nullptr);
  q_zero_.assign(nq, 0);
  fixed_revision_.assign(nq, 0);
  fixed_re_.assign(nq, {});
  fixed_im_.assign(nq, {});
  fixed_zero_.assign(nq, {});
  const std::size_t nu = static_cast<std::size_t>(pr.nu);
  m_re_.assign(nu * nu * kLanes, 0.0);
  m_im_.assign(m_re_.size(), 0.0);
  pivot_rows_.assign(nu * kLanes, 0.0);
  inverse_re_.assign(nu * kLanes, 0.0);
  inverse_im_.assign(nu * kLanes, 0.0);
  x_re_.assign(nu * pr.nv * kLanes, 0.0);
  x_im_.assign(x_re_.size(), 0.0);
  const std::size_t grid_size = grid_.size();
  padded_size_ = (grid_size + kLanes - 1) / kLanes * kLanes;
  const std::size_t nk = padded_size_;
  const int nm = plant_.num_models();
  p_re_.assign(static_cast<std::size_t>(nm) * pr.ny * nu * nk, 0.0);
  p_im_.assign(p_re_.size(), 0.0);
  for (int m = 0; m < nm; ++m) {
    for (std::size_t k = 0; k < nk; ++k) {
      const Eigen::MatrixXcd& p = plant_.on_grid(m, std::min(k, grid_size - 1));
      for (int t = 0; t < pr.ny; ++t) {
        for (std::size_t j = 0; j < nu; ++j) {
          const std::size_t at = ((static_cast<std::size_t>(m) * pr.ny + t) * nu + j) * nk + k;
          p_re_[at] = p(t, static_cast<Eigen::Index>(j)).real();
          p_im_[at] = p(t, static_cast<Eigen::Index>(j)).imag();
        }
      }
    }
  }
  const std::size_t nb = arch_.diagram().blocks.size();
  constant_.assign(nb, nullptr);
  cached_.assign(nb, 0);
  tuned_re_.assign(nb, {});
  tuned_im_.assign(nb, {});
}

char GridSweep::zero_kind(const double* re, const double* im) {
  int zeros = 0;
  for (int l = 0; l < kLanes; ++l) {
    if (re[l] == 0.0 && im[l] == 0.0) ++zeros;
  }
  return zeros == 0 ? 0 : (zeros == kLanes ? 2 : 1);
}

namespace {

// d += g s on every lane: complex_mul, then std::complex's +=.
AEROTUNE_CLONE_INLINE void multiply_add_lanes(const double* gr, const double* gi, const double* sr,
                                              const double* si, double* dr, double* di) {
  using namespace kernels::lanes;
  for (int g = 0; g < GridSweep::kLanes; g += 4) {
    const Complex4 t = mul(load(gr + g, gi + g), load(sr + g, si + g));
    store(dr + g, di + g, add(load(dr + g, di + g), t));
  }
}

}  // namespace

// Input q's coefficient at every grid point, from its fixed block's grid
// cache (filled where empty), and its zero kind per chunk.
void GridSweep::fixed_coefficients(std::size_t q) {
  const auto& st = program_.steps[step_of_input_[q]];
  const int input_port = program_.inputs[q].input_port;
  const std::size_t chunks = padded_size_ / kLanes;
  const double ts = arch_.sample_time();
  auto& re = fixed_re_[q];
  auto& im = fixed_im_[q];
  re.resize(padded_size_);
  im.resize(padded_size_);
  for (std::size_t k = 0; k < padded_size_; ++k) {
    const std::size_t at = std::min(k, grid_.size() - 1);
    const cd v = blocks_.cached_response(st.block, z_of(grid_[at], ts),
                                         static_cast<int>(at))(st.port, input_port);
    re[k] = v.real();
    im[k] = v.imag();
  }
  fixed_zero_[q].resize(chunks);
  for (std::size_t c = 0; c < chunks; ++c) {
    fixed_zero_[q][c] = zero_kind(re.data() + c * kLanes, im.data() + c * kLanes);
  }
  fixed_revision_[q] = arch_.diagram().blocks[st.block].block->revision();
}

// The controller program on the lanes of grid points k0 .. k0 + kLanes - 1,
// as the point path's controller pass at each.
AEROTUNE_VECTOR_CLONES void GridSweep::controller(int k0) {
  const ControllerProgram& pr = program_;
  const std::size_t nk = grid_.size();
  const auto& blocks = arch_.diagram().blocks;
  const double ts = arch_.sample_time();
  double z_re[kLanes], z_im[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    // Lanes past the grid's end repeat its last point (and are not read).
    const std::size_t k = std::min(static_cast<std::size_t>(k0 + l), nk - 1);
    const cd z = z_of(grid_[k], ts);
    z_re[l] = z.real();
    z_im[l] = z.imag();
  }
  // Block responses, as BlockResponses::response point by point: a
  // stateless block's constant one, a fixed block's from the grid cache, a
  // tuned block's computed at each lane.
  for (int b : pr.active_blocks) {
    constant_[b] = blocks[b].block->constant_response();
    cached_[b] = constant_[b] == nullptr && blocks_.cached(b);
    if (constant_[b] != nullptr || cached_[b]) continue;
    const Block& block = *blocks[b].block;
    const std::size_t size = block.outputs().size() * block.inputs().size() * kLanes;
    if (tuned_re_[b].size() != size) {
      tuned_re_[b].resize(size);
      tuned_im_[b].resize(size);
    }
    block.frequency_response_lanes(z_re, z_im, kLanes, tuned_re_[b].data(), tuned_im_[b].data());
  }
  const std::size_t chunk = static_cast<std::size_t>(k0 / kLanes);
  for (std::size_t q = 0; q < pr.inputs.size(); ++q) {
    const auto& st = pr.steps[step_of_input_[q]];
    const int input_port = pr.inputs[q].input_port;
    const Block& block = *blocks[st.block].block;
    if (constant_[st.block] != nullptr) {
      const cd v = (*constant_[st.block])(st.port, input_port);
      double* gr = g_re_.data() + q * kLanes;
      double* gi = g_im_.data() + q * kLanes;
      std::fill_n(gr, kLanes, v.real());
      std::fill_n(gi, kLanes, v.imag());
      q_re_[q] = gr;
      q_im_[q] = gi;
      q_zero_[q] = v == 0.0 ? 2 : 0;
      continue;
    }
    if (cached_[st.block]) {
      if (fixed_revision_[q] != block.revision()) fixed_coefficients(q);
      q_re_[q] = fixed_re_[q].data() + k0;
      q_im_[q] = fixed_im_[q].data() + k0;
      q_zero_[q] = fixed_zero_[q][chunk];
      continue;
    }
    const std::size_t at =
        (st.port * block.inputs().size() + static_cast<std::size_t>(input_port)) * kLanes;
    q_re_[q] = tuned_re_[st.block].data() + at;
    q_im_[q] = tuned_im_[st.block].data() + at;
    q_zero_[q] = zero_kind(q_re_[q], q_im_[q]);
  }
  double* re = re_.data();
  double* im = im_.data();
  for (const auto& st : pr.steps) {
    for (int e = pr.begin(st.signal); e < pr.end(st.signal); ++e) {
      std::fill_n(re + static_cast<std::size_t>(e) * kLanes, kLanes, 0.0);
      std::fill_n(im + static_cast<std::size_t>(e) * kLanes, kLanes, 0.0);
    }
    for (int q = st.first_input; q < st.first_input + st.num_inputs; ++q) {
      if (q_zero_[q] == 2) continue;
      const double* gr = q_re_[q];
      const double* gi = q_im_[q];
      const auto& in = pr.inputs[q];
      for (int o = in.first_op; o < in.first_op + in.num_ops; ++o) {
        const std::size_t src = static_cast<std::size_t>(pr.ops[o].first) * kLanes;
        const std::size_t dst = static_cast<std::size_t>(pr.ops[o].second) * kLanes;
        if (q_zero_[q] == 0) {
          multiply_add_lanes(gr, gi, re + src, im + src, re + dst, im + dst);
          continue;
        }
        for (int l = 0; l < kLanes; ++l) {  // a zero coefficient adds nothing, as point by point
          if (gr[l] == 0.0 && gi[l] == 0.0) continue;
          const cd t = complex_mul(cd(gr[l], gi[l]), cd(re[src + l], im[src + l]));
          re[dst + l] += t.real();
          im[dst + l] += t.imag();
        }
      }
    }
    if (st.injection_entry >= 0) {
      for (int l = 0; l < kLanes; ++l) re[static_cast<std::size_t>(st.injection_entry) * kLanes + l] += 1.0;
    }
  }
}

// M = I - U_y P of model m at every lane, as the point path's closure rows.
AEROTUNE_VECTOR_CLONES void GridSweep::closure_matrix(int m, int k0) {
  const ControllerProgram& pr = program_;
  const std::size_t nk = padded_size_;
  const int nu = pr.nu;
  for (int i = 0; i < nu; ++i) {
    const int s = pr.plant_input_signal[i];
    for (int j = 0; j < nu; ++j) {
      double* mr = m_re_.data() + (static_cast<std::size_t>(i) * nu + j) * kLanes;
      double* mi = m_im_.data() + (static_cast<std::size_t>(i) * nu + j) * kLanes;
      std::fill_n(mr, kLanes, i == j ? 1.0 : 0.0);
      std::fill_n(mi, kLanes, 0.0);
      for (int e = pr.y_begin[s]; e < pr.end(s); ++e) {
        const int t = pr.column[e] - pr.nv;
        const std::size_t at = ((static_cast<std::size_t>(m) * pr.ny + t) * nu + j) * nk;
        const double* rr = re_.data() + static_cast<std::size_t>(e) * kLanes;
        const double* ri = im_.data() + static_cast<std::size_t>(e) * kLanes;
        const double* qr = p_re_.data() + at + k0;
        const double* qi = p_im_.data() + at + k0;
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

// X's columns closure_.x_columns(): M^-1 times U_v's, on every lane.
void GridSweep::solve() {
  const ControllerProgram& pr = program_;
  const int nu = pr.nu;
  kernels::lu_factor_lanes(nu, m_re_.data(), m_im_.data(), pivot_rows_.data(), inverse_re_.data(),
                           inverse_im_.data());
  for (int c : closure_.x_columns()) {
    double* xr = x_re_.data() + static_cast<std::size_t>(c) * nu * kLanes;
    double* xi = x_im_.data() + static_cast<std::size_t>(c) * nu * kLanes;
    for (int i = 0; i < nu; ++i) {  // U_v's column c
      const int e = pr.entry(pr.plant_input_signal[i], c);
      double* dr = xr + static_cast<std::size_t>(i) * kLanes;
      double* di = xi + static_cast<std::size_t>(i) * kLanes;
      if (e < 0) {
        std::fill_n(dr, kLanes, 0.0);
        std::fill_n(di, kLanes, 0.0);
      } else {
        std::copy_n(re_.data() + static_cast<std::size_t>(e) * kLanes, kLanes, dr);
        std::copy_n(im_.data() + static_cast<std::size_t>(e) * kLanes, kLanes, di);
      }
    }
    kernels::lu_solve_lanes(nu, m_re_.data(), m_im_.data(), pivot_rows_.data(),
                            inverse_re_.data(), inverse_im_.data(), xr, xi);
  }
}

void GridSweep::run(const std::vector<std::pair<int, int>>& entries, Eigen::MatrixXcd& out) {
  const int nk = static_cast<int>(grid_.size());
  const int nu = program_.nu;
  const auto ne = static_cast<Eigen::Index>(entries.size());
  for (int k0 = 0; k0 < nk; k0 += kLanes) {
    controller(k0);
    const int lanes = std::min(kLanes, nk - k0);
    for (int m = 0; m < plant_.num_models(); ++m) {
      closure_matrix(m, k0);
      if (!closure_.x_columns().empty()) solve();
      for (int l = 0; l < lanes; ++l) {
        const int k = k0 + l;
        const auto value = [&](int e) {
          const std::size_t at = static_cast<std::size_t>(e) * kLanes + l;
          return cd(re_[at], im_[at]);
        };
        const auto x = [&](int j, int c) {
          const std::size_t at = (static_cast<std::size_t>(c) * nu + j) * kLanes + l;
          return cd(x_re_[at], x_im_[at]);
        };
        const Eigen::Index col = static_cast<Eigen::Index>(m) * ne;
        closure_.close(plant_.on_grid(m, static_cast<std::size_t>(k)), entries, value, x,
                       [&](std::size_t e, cd v) { out(k, col + static_cast<Eigen::Index>(e)) = v; });
      }
    }
  }
}

}  // namespace aerotune::frequency_detail
