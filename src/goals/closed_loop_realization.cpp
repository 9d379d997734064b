#include "goals/closed_loop_realization.hpp"

#include <cstdint>
#include <cstring>

namespace aerotune::goals_detail {

namespace {

// Whether x[0..n) are all +-0 (NaN is not): the bits without the sign, OR-ed,
// a loop the compiler vectorises, unlike the compare-and-branch scan.
bool all_zero(const double* x, int n) {
  std::uint64_t bits = 0;
  for (int i = 0; i < n; ++i) {
    std::uint64_t b;
    std::memcpy(&b, x + i, sizeof b);
    bits |= b & 0x7fffffffffffffffULL;
  }
  return bits == 0;
}

// f(i, j, m(i, j)) for every nonzero of m, column by column; the derivative
// matrices are mostly zero columns, which the vectorised test skips.
template <typename F>
void for_each_nonzero(const Eigen::MatrixXd& m, F f) {
  const auto rows = static_cast<int>(m.rows());
  for (int j = 0; j < static_cast<int>(m.cols()); ++j) {
    const double* col = m.data() + static_cast<std::size_t>(j) * rows;
    if (all_zero(col, rows)) continue;
    for (int i = 0; i < rows; ++i) {
      if (col[i] != 0.0) f(i, j, col[i]);
    }
  }
}

}  // namespace

void DerivativeIndex::build(const ClosedLoopModel& loop) {
  const ClosedLoopDerivatives& d = loop.derivatives;
  const int n = loop.system.num_states();
  std::vector<int> row_pos(n, -1), col_pos(n, -1);
  entries.resize(d.derivatives.size());
  for (std::size_t p = 0; p < d.derivatives.size(); ++p) {
    auto& list = entries[p];
    list.clear();
    for_each_nonzero(d.derivatives[p].da, [&](int i, int j, double v) {
      list.push_back({i, j, 0, 0, v});
      row_pos[i] = col_pos[j] = 0;
    });
  }
  rows.clear();
  cols.clear();
  for (int i = 0; i < n; ++i) {
    if (row_pos[i] == 0) {
      row_pos[i] = static_cast<int>(rows.size());
      rows.push_back(i);
    }
    if (col_pos[i] == 0) {
      col_pos[i] = static_cast<int>(cols.size());
      cols.push_back(i);
    }
  }
  for (auto& list : entries) {
    for (auto& e : list) {
      e.sub_row = row_pos[e.row];
      e.sub_col = col_pos[e.col];
    }
  }
  // Where any tunable's dC and dB are nonzero: the adjoint's state sets
  // need only these patterns, not each derivative.
  const Eigen::Index no = loop.system.num_outputs(), ni = loop.system.num_inputs();
  dc_nonzero.assign(static_cast<std::size_t>(no) * n, 0);
  db_nonzero.assign(static_cast<std::size_t>(n) * ni, 0);
  for (const RealizationDerivative& der : d.derivatives) {
    for_each_nonzero(der.dc, [&](int r, int i, double) {
      dc_nonzero[static_cast<std::size_t>(r) * n + i] = 1;
    });
    for_each_nonzero(der.db, [&](int i, int q, double) {
      db_nonzero[static_cast<std::size_t>(q) * n + i] = 1;
    });
  }
}

ClosedLoopRealizations::ClosedLoopRealizations(const Architecture& architecture,
                                               const std::vector<int>& tunables,
                                               const TimeRequests& requests,
                                               const long long& version, GoalContextStats& stats)
    : architecture_(architecture),
      tunables_(tunables),
      requests_(requests),
      version_(version),
      stats_(stats),
      models_(architecture.num_models()) {}

void ClosedLoopRealizations::reset() {
  for (PerModel& m : models_) {
    m.version = -1;
    m.has_derivatives = false;
    m.graph_version = -1;
  }
}

const ClosedLoopModel& ClosedLoopRealizations::get(int model, bool derivatives) {
  PerModel& c = models_[model];
  if (c.version != version_ || (derivatives && !c.has_derivatives)) {
    const auto& inputs = requests_.union_inputs();
    const auto& outputs = requests_.union_outputs();
    if (derivatives) {
      c.loop.derivatives.parameters = tunables_;
      c.loop.system = architecture_.closed_loop(model, inputs, outputs, &c.loop.derivatives);
      c.index.build(c.loop);
    } else {
      c.loop.system = architecture_.closed_loop(model, inputs, outputs);
    }
    ++stats_.closed_loops;
    // Same parameters give the same bits, so simulations and eigenvalues
    // already computed at this version stay valid when only derivatives are added.
    if (c.version != version_) c.has_derivatives = false;
    c.has_derivatives = c.has_derivatives || derivatives;
    c.version = version_;
  }
  return c.loop;
}

const StateGraph& ClosedLoopRealizations::graph(int model) {
  PerModel& c = models_[model];
  if (c.graph_version != version_) {
    c.graph.assign(c.loop.system.a());
    c.graph_version = version_;
  }
  return c.graph;
}

}  // namespace aerotune::goals_detail
