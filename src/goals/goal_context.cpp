#include "aerotune/goals/goal_context.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>

#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/lti/hessenberg_lu.hpp"
#include "kernels/small_matvec.hpp"

namespace aerotune {

using kernels::small_matvec;

namespace {

std::vector<double> make_grid(const FrequencyGridOptions& o, double ts) {
  const double nyquist_hz = 0.5 / ts;
  const auto fail = [](const std::string& what) {
    throw InputError("goal context: " + what);
  };
  if (!(o.from_hz > 0.0) || !std::isfinite(o.from_hz)) {
    fail(fmt::format("grid.from_hz must be a finite frequency > 0 Hz (got {})", o.from_hz));
  }
  if (!(o.nyquist_fraction > 0.0 && o.nyquist_fraction < 1.0)) {
    fail(fmt::format("grid.nyquist_fraction must be in (0, 1) (got {})", o.nyquist_fraction));
  }
  if (o.points < 2) fail(fmt::format("grid.points must be >= 2 (got {})", o.points));
  double to_hz = o.to_hz;
  if (to_hz == 0.0) {
    to_hz = o.nyquist_fraction * nyquist_hz;
  } else if (!(to_hz < nyquist_hz) || !std::isfinite(to_hz)) {
    fail(fmt::format("grid.to_hz must be below Nyquist, {} Hz (got {}); 0 means just below it",
                     nyquist_hz, to_hz));
  }
  if (!(to_hz > o.from_hz)) {
    fail(fmt::format("the grid must end above grid.from_hz = {} Hz (it ends at {} Hz)", o.from_hz,
                     to_hz));
  }
  return logspace(2.0 * M_PI * o.from_hz, 2.0 * M_PI * to_hz, o.points);
}

void validate(const GoalContextOptions& o) {
  if (!(o.peak_search.frequency_rel_tol > 0.0)) {
    throw InputError(fmt::format("goal context: peak_search.frequency_rel_tol must be > 0 (got {})",
                                 o.peak_search.frequency_rel_tol));
  }
  if (o.peak_search.max_evaluations_per_peak < 1) {
    throw InputError(
        fmt::format("goal context: peak_search.max_evaluations_per_peak must be >= 1 (got {})",
                    o.peak_search.max_evaluations_per_peak));
  }
  if (o.refine_extra < 0) {
    throw InputError(
        fmt::format("goal context: refine_extra must be >= 0 (got {})", o.refine_extra));
  }
  if (!(o.refine_fraction >= 0.0 && o.refine_fraction <= 1.0)) {
    throw InputError(fmt::format("goal context: refine_fraction must be in [0, 1] (got {})",
                                 o.refine_fraction));
  }
  if (o.memo_size < 1) {
    throw InputError(fmt::format("goal context: memo_size must be >= 1 (got {})", o.memo_size));
  }
}

// Index of `name` in `list`, appended when absent.
int intern(std::vector<std::string>& list, const std::string& name, bool& added) {
  const auto it = std::find(list.begin(), list.end(), name);
  if (it != list.end()) return static_cast<int>(it - list.begin());
  list.push_back(name);
  added = true;
  return static_cast<int>(list.size()) - 1;
}

}  // namespace

struct GoalContext::Channel {
  int input = 0, output = 0;  // indices into the union inputs / outputs
  std::string input_name, output_name;
  struct Memo {
    double w = -1.0;
    long long version = -1;
    std::complex<double> value;
    Eigen::VectorXcd gradient;
  };
  struct PerModel {
    std::unique_ptr<ClosedLoopFrequencyResponse> evaluator;  // built on first use
    std::vector<Memo> memo, derivative_memo;
    int memo_next = 0, derivative_memo_next = 0;
    std::vector<Eigen::MatrixXcd> out;
    std::vector<std::vector<Eigen::MatrixXcd>> dout;
  };
  std::vector<PerModel> models;
};

struct GoalContext::ModelCache {
  ClosedLoopModel loop;
  long long version = -1;
  bool has_derivatives = false;
  std::vector<StepSimulation> steps;  // per union input
  std::vector<long long> step_version;
  // Nonzero pattern of A at `pattern_version`: into[j] = states i with
  // A(j, i) != 0 (j's update reads i), from[i] = states j with A(j, i) != 0.
  std::vector<std::vector<int>> into, from;
  long long pattern_version = -1;
  // Per union input: the reachable block of A and B (for step and
  // step_final_value) and the factorisation of I - A on it.
  struct Reach {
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
  std::vector<Reach> reach;
  Eigen::MatrixXd y_moved;  // step(): C x on the moved rows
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
  std::vector<int> sel_rows, sel_cols;           // positions in da_rows / da_cols kept
  std::vector<std::vector<std::pair<int, double>>> term_entries;  // per adjoint term: (p, C)
  std::vector<int> sub_row_sel, sub_col_sel;     // da sub position -> kept position or -1
  ClosedLoopEigen eigen;
  long long eigen_version = -1;
  // Eigenvalue scratch: the strongly connected components of A's pattern.
  std::vector<char> assigned;
  std::vector<int> reach_fwd, reach_bwd, component;
  Eigen::MatrixXd block;
  Eigen::EigenSolver<Eigen::MatrixXd> eigen_solver;
  bool stable = false;
  // The components at eigen_version: their states (ascending), each
  // state's component, and each eigenvalue's.
  std::vector<std::vector<int>> components;
  std::vector<int> component_of, eigen_component;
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
  // The derivatives' dA are sparse (on the reference loop 204 of 34 x 34
  // entries are nonzero for any tunable, 284 in all): the union of their
  // nonzero rows and columns, and each tunable's entries, built with the
  // derivatives. Gradients then need sum_k lambda x^T only on that
  // sub-block, and each <dA, .> is a short sum.
  struct DaEntry {
    int row, col;          // state indices
    int sub_row, sub_col;  // positions in da_rows, da_cols
    double value;
  };
  std::vector<int> da_rows, da_cols;
  // Any tunable's dC nonzero at (output r, state i): [r * n + i]; dB's at
  // (state i, input q): [q * n + i].
  std::vector<char> dc_nonzero, db_nonzero;
  std::vector<std::vector<DaEntry>> da_entries;  // per tunable
  Eigen::MatrixXd lambda_sub, x_sub, g_sub;      // scratch
  // Eigenvectors: A = Q H Q^T once per version (H upper Hessenberg), then
  // inverse iteration on H - shift I costs O(n^2) per eigenvalue.
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hessenberg;
  Eigen::MatrixXd h, q;
  long long hessenberg_version = -1;
  HessenbergLu shifted_lu;
  Eigen::VectorXcd v, w;
  Eigen::VectorXd vr, vi;
  std::vector<int> block_pos;
};

GoalContext::GoalContext(const Architecture& architecture, const GoalContextOptions& options)
    : architecture_(architecture),
      options_(options),
      tunables_(architecture.tunable_parameters()),
      grid_(make_grid(options.grid, architecture.sample_time())) {
  validate(options_);
  for (int m = 0; m < architecture.num_models(); ++m) {
    models_.push_back(std::make_unique<ModelCache>());
  }
  channel_plant_sources_.assign(architecture.num_models(), nullptr);
}

GoalContext::~GoalContext() = default;

void GoalContext::prepare() { ++version_; }

// --- Frequency domain ------------------------------------------------------

int GoalContext::frequency_channel(const std::string& input, const std::string& output) {
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    if (channels_[c]->input_name == input && channels_[c]->output_name == output) {
      return static_cast<int>(c);
    }
  }
  architecture_.signal_index(input);  // InputError for unknown names
  architecture_.signal_index(output);
  auto channel = std::make_unique<Channel>();
  bool added = false;
  channel->input = intern(frequency_inputs_, input, added);
  channel->output = intern(frequency_outputs_, output, added);
  channel->input_name = input;
  channel->output_name = output;
  channel->models.resize(architecture_.num_models());
  for (auto& pm : channel->models) {
    pm.memo.resize(options_.memo_size);
    pm.derivative_memo.resize(std::min(options_.memo_size, 4));
  }
  if (added) frequency_union_changed_ = true;
  channels_.push_back(std::move(channel));
  return static_cast<int>(channels_.size()) - 1;
}

std::string GoalContext::frequency_channel_name(int channel) const {
  const Channel& c = *channels_.at(channel);
  return c.input_name + " -> " + c.output_name;
}

void GoalContext::ensure_frequency_union() {
  if (!frequency_union_changed_ && grid_evaluator_) return;
  // Goals register channels as they first evaluate, so the union grows a few
  // times: each new evaluator takes the plant's grid responses over.
  grid_evaluator_ = grid_evaluator_
                        ? std::make_unique<ClosedLoopFrequencyResponse>(
                              *grid_evaluator_, frequency_inputs_, frequency_outputs_)
                        : std::make_unique<ClosedLoopFrequencyResponse>(
                              architecture_, frequency_inputs_, frequency_outputs_, grid_);
  grid_version_ = -1;
  frequency_union_changed_ = false;
}

void GoalContext::ensure_grid() {
  ensure_frequency_union();
  // A channel registered since the last sweep needs its entry swept too.
  if (grid_version_ == version_ && grid_entries_.size() == channels_.size()) return;
  grid_entries_.clear();
  for (const auto& c : channels_) grid_entries_.emplace_back(c->output, c->input);
  grid_evaluator_->evaluate_entries_on_grid(grid_entries_, grid_values_);
  grid_version_ = version_;
  ++stats_.grid_sweeps;
}

const std::complex<double>* GoalContext::grid_column(int channel, int model) {
  channels_.at(channel);
  ensure_grid();
  if (model < 0 || model >= architecture_.num_models()) {
    throw InputError(fmt::format("goal context: model index {} out of range", model));
  }
  const auto column = static_cast<Eigen::Index>(channel) +
                      static_cast<Eigen::Index>(model) * static_cast<Eigen::Index>(channels_.size());
  return grid_values_.col(column).data();
}

std::complex<double> GoalContext::grid_value(int channel, int model, int k) {
  const std::complex<double>* column = grid_column(channel, model);
  if (k < 0 || k >= static_cast<int>(grid_.size())) {
    throw InputError(fmt::format("goal context: grid index {} out of range", k));
  }
  return column[k];
}

const std::vector<double>& GoalContext::inverse_bound_on_grid(const BoundProfile& profile) {
  const auto same = [&](const GridBound& g) {
    if (g.points.size() != profile.points().size()) return false;
    for (std::size_t i = 0; i < g.points.size(); ++i) {
      if (g.points[i].frequency_hz != profile.points()[i].frequency_hz ||
          g.points[i].gain_db != profile.points()[i].gain_db) {
        return false;
      }
    }
    return true;
  };
  for (const GridBound& g : grid_bounds_) {
    if (same(g)) return g.inverse;
  }
  GridBound g;
  g.points = profile.points();
  for (double w : grid_) {
    const double f = w / (2.0 * M_PI);
    g.inverse.push_back(std::pow(10.0, -profile.segment_gain_db(profile.segment_of(f), f) / 20.0));
  }
  grid_bounds_.push_back(std::move(g));
  return grid_bounds_.back().inverse;
}

// The single-channel evaluator of one model, built on first use. Its grid
// is one point: it only serves off-grid frequencies. The model's first one
// reduces the plant (modal or Hessenberg form); the others take its
// reduction over.
ClosedLoopFrequencyResponse& GoalContext::channel_evaluator(int channel, int model) {
  Channel& c = *channels_.at(channel);
  std::unique_ptr<ClosedLoopFrequencyResponse>& e = c.models.at(model).evaluator;
  if (e) return *e;
  const ClosedLoopFrequencyResponse*& source = channel_plant_sources_.at(model);
  std::vector<std::string> in{c.input_name}, out{c.output_name};
  if (source != nullptr) {
    e = std::make_unique<ClosedLoopFrequencyResponse>(*source, std::move(in), std::move(out));
  } else {
    e = std::make_unique<ClosedLoopFrequencyResponse>(architecture_, model, std::move(in),
                                                      std::move(out),
                                                      std::vector<double>{grid_.front()});
    source = e.get();
  }
  return *e;
}

std::complex<double> GoalContext::value_at(int channel, int model, double w) {
  Channel& c = *channels_.at(channel);
  Channel::PerModel& pm = c.models.at(model);
  for (const auto& m : pm.memo) {
    if (m.version == version_ && m.w == w) return m.value;
  }
  const auto it = std::lower_bound(grid_.begin(), grid_.end(), w);
  if (it != grid_.end() && *it == w) {
    return grid_value(channel, model, static_cast<int>(it - grid_.begin()));
  }
  auto& e = channel_evaluator(channel, model);
  e.evaluate_at(w, pm.out);
  ++stats_.point_evaluations;
  auto& slot = pm.memo[pm.memo_next];
  pm.memo_next = (pm.memo_next + 1) % static_cast<int>(pm.memo.size());
  slot.w = w;
  slot.version = version_;
  slot.value = pm.out[0](0, 0);
  return slot.value;
}

void GoalContext::derivatives_at(int channel, int model, double w, std::complex<double>& value,
                                 Eigen::VectorXcd& gradient) {
  Channel& c = *channels_.at(channel);
  Channel::PerModel& pm = c.models.at(model);
  for (const auto& m : pm.derivative_memo) {
    if (m.version == version_ && m.w == w) {
      value = m.value;
      gradient = m.gradient;
      return;
    }
  }
  auto& e = channel_evaluator(channel, model);
  e.evaluate_with_derivatives_at(w, tunables_, pm.out, pm.dout);
  ++stats_.derivative_evaluations;
  auto& slot = pm.derivative_memo[pm.derivative_memo_next];
  pm.derivative_memo_next = (pm.derivative_memo_next + 1) % static_cast<int>(pm.derivative_memo.size());
  slot.w = w;
  slot.version = version_;
  slot.value = pm.out[0](0, 0);
  slot.gradient.resize(num_tunables());
  for (int j = 0; j < num_tunables(); ++j) slot.gradient(j) = pm.dout[0][j](0, 0);
  value = slot.value;
  gradient = slot.gradient;
}

// --- Time domain -----------------------------------------------------------

int GoalContext::time_request(const std::vector<std::string>& inputs,
                              const std::vector<std::string>& outputs, int steps) {
  if (steps < 1) {
    throw InputError(fmt::format("time-domain request: horizon must be >= 1 sample (got {})", steps));
  }
  for (const auto& s : inputs) architecture_.signal_index(s);  // InputError for unknown names
  for (const auto& s : outputs) architecture_.signal_index(s);
  TimeRequest t;
  bool added = false;
  for (const auto& s : inputs) t.inputs.push_back(intern(union_inputs_, s, added));
  for (const auto& s : outputs) t.outputs.push_back(intern(union_outputs_, s, added));
  if (steps > union_steps_) {
    union_steps_ = steps;
    added = true;
  }
  if (added) union_changed_ = true;
  for (std::size_t h = 0; h < time_requests_.size(); ++h) {
    if (time_requests_[h].inputs == t.inputs && time_requests_[h].outputs == t.outputs) {
      return static_cast<int>(h);
    }
  }
  // A new request can pair known signals anew: the simulations' output
  // sets change (on first use only; a goal asks the same each evaluation).
  union_changed_ = true;
  time_requests_.push_back(std::move(t));
  return static_cast<int>(time_requests_.size()) - 1;
}

const std::vector<int>& GoalContext::time_inputs(int handle) const {
  return time_requests_.at(handle).inputs;
}
const std::vector<int>& GoalContext::time_outputs(int handle) const {
  return time_requests_.at(handle).outputs;
}

void GoalContext::ensure_union() {
  if (!union_changed_) return;
  for (auto& m : models_) {
    m->version = -1;
    m->has_derivatives = false;
    m->eigen_version = -1;
    m->steps.assign(union_inputs_.size(), StepSimulation{});
    m->step_version.assign(union_inputs_.size(), -1);
    m->reach.assign(union_inputs_.size(), ModelCache::Reach{});
    m->pattern_version = -1;
  }
  input_rows_.assign(union_inputs_.size(), {});
  for (const TimeRequest& t : time_requests_) {
    for (int i : t.inputs) {
      input_rows_[i].insert(input_rows_[i].end(), t.outputs.begin(), t.outputs.end());
    }
  }
  for (auto& rows : input_rows_) {
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  }
  union_changed_ = false;
}

GoalContext::ModelCache& GoalContext::model_cache(int model) {
  if (model < 0 || model >= static_cast<int>(models_.size())) {
    throw InputError(fmt::format("goal context: model index {} out of range", model));
  }
  ensure_union();
  return *models_[model];
}

namespace {

// <dA, G> over dA's nonzero entries, G given on the kept rows and columns
// of the (da_rows, da_cols) sub-block (row_sel / col_sel map a sub-block
// position to its kept position, -1 where G is zero).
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

// Closes `mark` (seeds set to 1) under `edges` (edges[i]: the states i leads
// to) and lists the marked states in ascending order.
void close_set(const std::vector<std::vector<int>>& edges, std::vector<char>& mark,
               std::vector<int>& stack, std::vector<int>& out) {
  stack.clear();
  for (std::size_t i = 0; i < mark.size(); ++i) {
    if (mark[i]) stack.push_back(static_cast<int>(i));
  }
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int j : edges[i]) {
      if (!mark[j]) {
        mark[j] = 1;
        stack.push_back(j);
      }
    }
  }
  out.clear();
  for (std::size_t i = 0; i < mark.size(); ++i) {
    if (mark[i]) out.push_back(static_cast<int>(i));
  }
}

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

void GoalContext::index_derivatives(ModelCache& c) {
  const ClosedLoopDerivatives& d = c.loop.derivatives;
  const int n = c.loop.system.num_states();
  std::vector<int> row_pos(n, -1), col_pos(n, -1);
  c.da_entries.resize(d.derivatives.size());
  for (std::size_t p = 0; p < d.derivatives.size(); ++p) {
    auto& list = c.da_entries[p];
    list.clear();
    for_each_nonzero(d.derivatives[p].da, [&](int i, int j, double v) {  // ~10 entries of n^2
      list.push_back({i, j, 0, 0, v});
      row_pos[i] = col_pos[j] = 0;
    });
  }
  c.da_rows.clear();
  c.da_cols.clear();
  for (int i = 0; i < n; ++i) {
    if (row_pos[i] == 0) {
      row_pos[i] = static_cast<int>(c.da_rows.size());
      c.da_rows.push_back(i);
    }
    if (col_pos[i] == 0) {
      col_pos[i] = static_cast<int>(c.da_cols.size());
      c.da_cols.push_back(i);
    }
  }
  for (auto& list : c.da_entries) {
    for (auto& e : list) {
      e.sub_row = row_pos[e.row];
      e.sub_col = col_pos[e.col];
    }
  }
  // Where any tunable's dC and dB are nonzero: the adjoint's state sets
  // need only these patterns, not each derivative.
  const Eigen::Index no = c.loop.system.num_outputs(), ni = c.loop.system.num_inputs();
  c.dc_nonzero.assign(static_cast<std::size_t>(no) * n, 0);
  c.db_nonzero.assign(static_cast<std::size_t>(n) * ni, 0);
  for (const RealizationDerivative& der : d.derivatives) {
    for_each_nonzero(der.dc, [&](int r, int i, double) {
      c.dc_nonzero[static_cast<std::size_t>(r) * n + i] = 1;
    });
    for_each_nonzero(der.db, [&](int i, int q, double) {
      c.db_nonzero[static_cast<std::size_t>(q) * n + i] = 1;
    });
  }
}

const ClosedLoopModel& GoalContext::closed_loop(int model, bool derivatives) {
  ModelCache& c = model_cache(model);
  if (c.version != version_ || (derivatives && !c.has_derivatives)) {
    if (derivatives) {
      c.loop.derivatives.parameters = tunables_;
      c.loop.system =
          architecture_.closed_loop(model, union_inputs_, union_outputs_, &c.loop.derivatives);
    } else {
      c.loop.system = architecture_.closed_loop(model, union_inputs_, union_outputs_);
    }
    if (derivatives) index_derivatives(c);
    ++stats_.closed_loops;
    // Same parameters give the same bits, so simulations and eigenvalues
    // already computed at this version stay valid when only derivatives are added.
    if (c.version != version_) c.has_derivatives = false;
    c.has_derivatives = c.has_derivatives || derivatives;
    c.version = version_;
  }
  return c.loop;
}

void GoalContext::ensure_pattern(ModelCache& c, const StateSpace& sys) {
  if (c.pattern_version == version_) return;
  const int n = sys.num_states();
  c.into.resize(n);
  c.from.resize(n);
  for (int i = 0; i < n; ++i) {
    c.into[i].clear();
    c.from[i].clear();
  }
  const auto& a = sys.a();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (a(j, i) != 0.0) {
        c.into[j].push_back(i);
        c.from[i].push_back(j);
      }
    }
  }
  c.pattern_version = version_;
}

void GoalContext::ensure_reach(int model, int input) {
  ModelCache& c = *models_[model];
  ModelCache::Reach& r = c.reach[input];
  if (r.version == version_) return;
  const StateSpace& sys = closed_loop(model, false).system;
  ensure_pattern(c, sys);
  const int n = sys.num_states();
  std::vector<int>& states = r.states;
  c.mark.assign(n, 0);
  for (int i = 0; i < n; ++i) c.mark[i] = sys.b()(i, input) != 0.0 ? 1 : 0;
  close_set(c.from, c.mark, c.stack, states);
  r.a = sys.a()(states, states);
  r.b = sys.b()(states, input);
  r.c = sys.c()(Eigen::all, states);
  r.extra.clear();
  r.version = version_;
  select_simulated(c, sys, input);
}

void GoalContext::select_simulated(ModelCache& c, const StateSpace& sys, int input) {
  ModelCache::Reach& r = c.reach[input];
  const int n = sys.num_states();
  // The reachable states that an output requested with this input reads,
  // directly or through other states, closed over A's predecessors: the
  // rest move no requested output (the command filters and feedforward of
  // the other axes, the loops' states no output of this axis sees).
  c.mark.assign(n, 0);
  for (int row : input_rows_[input]) {
    for (int i = 0; i < n; ++i) {
      if (sys.c()(row, i) != 0.0) c.mark[i] = 1;
    }
  }
  for (int j : r.extra) c.mark[j] = 1;
  close_set(c.into, c.mark, c.stack, c.candidates);
  std::vector<int>& sim = c.steps[input].states;
  sim.clear();
  std::set_intersection(r.states.begin(), r.states.end(), c.candidates.begin(), c.candidates.end(),
                        std::back_inserter(sim));
  r.sim_a = sys.a()(sim, sim);
  r.sim_b = sys.b()(sim, input);
  r.sim_rows.clear();
  for (int row : input_rows_[input]) {
    if ((sys.c()(row, sim).array() != 0.0).any()) r.sim_rows.push_back(row);
  }
  r.sim_c = sys.c()(r.sim_rows, sim);
  c.step_version[input] = -1;
}

bool GoalContext::cover_gradient(ModelCache& c, const ClosedLoopModel& loop, int input,
                                 const std::vector<int>& rows) {
  ModelCache::Reach& r = c.reach[input];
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
  for (const auto& list : c.da_entries) {
    for (const auto& e : list) {
      if (c.observed_pos[e.row] >= 0) need(e.col);
    }
  }
  for (int row : rows) {
    const char* nonzero = c.dc_nonzero.data() + static_cast<std::size_t>(row) * n;
    for (int i = 0; i < n; ++i) {
      if (nonzero[i]) need(i);
    }
  }
  if (widened) select_simulated(c, loop.system, input);
  return widened;
}

const StepSimulation& GoalContext::step(int model, int input) {
  ModelCache& c = model_cache(model);
  if (input < 0 || input >= num_union_inputs()) {
    throw InputError(fmt::format("goal context: time-domain input index {} out of range", input));
  }
  if (c.step_version[input] != version_) {
    const StateSpace& sys = closed_loop(model, false).system;
    ensure_reach(model, input);
    const ModelCache::Reach& r = c.reach[input];
    const int ns = static_cast<int>(r.sim_b.size());
    const int steps = union_steps_;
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
    for (int row : input_rows_[input]) s.y.row(row).setConstant(sys.d()(row, input));
    c.y_moved.noalias() = r.sim_c * s.x;
    for (std::size_t i = 0; i < r.sim_rows.size(); ++i) {
      s.y.row(r.sim_rows[i]) += c.y_moved.row(static_cast<Eigen::Index>(i));
    }
    c.step_version[input] = version_;
    ++stats_.simulations;
  }
  return c.steps[input];
}

void GoalContext::observe(ModelCache& c, const StateSpace& sys, const std::vector<int>& rows) {
  ensure_pattern(c, sys);
  const int n = sys.num_states();
  c.mark.assign(n, 0);
  for (int row : rows) {
    for (int i = 0; i < n; ++i) {
      if (sys.c()(row, i) != 0.0) c.mark[i] = 1;
    }
  }
  close_set(c.into, c.mark, c.stack, c.observed);
  const int no = static_cast<int>(c.observed.size());
  c.observed_pos.assign(n, -1);
  for (int p = 0; p < no; ++p) c.observed_pos[c.observed[p]] = p;
}

// The adjoint lambda = A^T lambda' + C^T g is needed only where the gradient
// reads it: on the rows of dA's entries from a state of `x_states` (where x
// moves) and on the rows of dB's entries for the input. Lambda on a state
// depends on lambda on that state's successors alone, so those rows and
// the states they reach form a closed system, and the adjoint on its
// co-reachable states is exact there. A yaw or heave step's gradient then
// runs on 8 states instead of the 30 that reach its outputs.
void GoalContext::restrict_adjoint(ModelCache& c, const ClosedLoopModel& loop, int input,
                                   const std::vector<int>& x_states) {
  const StateSpace& sys = loop.system;
  const int n = sys.num_states();
  c.in_x.assign(n, 0);
  for (int s : x_states) c.in_x[s] = 1;
  c.mark.assign(n, 0);
  for (int j = 0; j < num_tunables(); ++j) {
    for (const auto& e : c.da_entries[j]) {
      if (c.in_x[e.col]) c.mark[e.row] = 1;
    }
  }
  const char* db_nonzero = c.db_nonzero.data() + static_cast<std::size_t>(input) * n;
  for (int i = 0; i < n; ++i) {
    if (db_nonzero[i]) c.mark[i] = 1;
  }
  close_set(c.from, c.mark, c.stack, c.candidates);
  std::size_t kept = 0;
  for (int s : c.observed) {
    if (c.mark[s]) c.observed[kept++] = s;
  }
  c.observed.resize(kept);
  c.observed_pos.assign(n, -1);
  for (std::size_t p = 0; p < kept; ++p) c.observed_pos[c.observed[p]] = static_cast<int>(p);
  c.at_observed = sys.a()(c.observed, c.observed).transpose();
}

void GoalContext::select_adjoint_block(ModelCache& c, const std::vector<int>& x_states) {
  const int n = static_cast<int>(c.observed_pos.size());
  c.reached_pos.assign(n, -1);
  for (std::size_t p = 0; p < x_states.size(); ++p) c.reached_pos[x_states[p]] = static_cast<int>(p);
  c.sel_rows.clear();
  c.sel_cols.clear();
  c.sub_row_sel.assign(c.da_rows.size(), -1);
  c.sub_col_sel.assign(c.da_cols.size(), -1);
  for (std::size_t i = 0; i < c.da_rows.size(); ++i) {
    if (c.observed_pos[c.da_rows[i]] >= 0) {
      c.sub_row_sel[i] = static_cast<int>(c.sel_rows.size());
      c.sel_rows.push_back(static_cast<int>(i));
    }
  }
  for (std::size_t i = 0; i < c.da_cols.size(); ++i) {
    if (c.reached_pos[c.da_cols[i]] >= 0) {
      c.sub_col_sel[i] = static_cast<int>(c.sel_cols.size());
      c.sel_cols.push_back(static_cast<int>(i));
    }
  }
}

const ClosedLoopEigen& GoalContext::eigen(int model) {
  ModelCache& c = model_cache(model);
  if (c.eigen_version != version_) {
    const StateSpace& sys = closed_loop(model, false).system;
    const int n = sys.num_states();
    c.eigen.values.resize(n);
    if (n > 0) {
      // A permuted to block triangular form by the strongly connected
      // components of its pattern has the diagonal blocks' eigenvalues: the
      // command and feedforward filters sit outside the loops, so the QR
      // iteration (n^3) runs on the loops' blocks alone (16 and 6 of the
      // reference loop's 34 states).
      ensure_pattern(c, sys);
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
        close_set(c.from, c.mark, c.stack, c.reach_fwd);
        c.mark.assign(n, 0);
        c.mark[i] = 1;
        close_set(c.into, c.mark, c.stack, c.reach_bwd);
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
    c.eigen_version = version_;
  }
  return c.eigen;
}

bool GoalContext::eigenvalue_derivative(int model, int index, Eigen::VectorXcd& dz) {
  const ClosedLoopEigen& e = eigen(model);
  const ClosedLoopModel& loop = closed_loop(model, true);
  ModelCache& c = *models_[model];
  const int n = loop.system.num_states();
  const auto& a = loop.system.a();
  dz.setZero(num_tunables());
  const std::complex<double> z = e.values(index);
  // An eigenvalue of a component's diagonal block of the block triangular A
  // depends on that block alone while every dA entry between components
  // lies on an edge of A (a parameter at exactly 0 can remove one): its
  // right eigenvector is zero upstream of the block, its left one
  // downstream, and w^H dA v needs both only on the block. Else the whole A.
  if (c.block_check_version != version_) {
    c.blocks_hold = true;
    for (const auto& list : c.da_entries) {
      for (const auto& entry : list) {
        const bool between = c.component_of[entry.row] != c.component_of[entry.col];
        if (between && a(entry.row, entry.col) == 0.0) c.blocks_hold = false;
      }
    }
    c.block_check_version = version_;
  }
  const Eigen::MatrixXd* h = &c.h;
  const Eigen::MatrixXd* q = &c.q;
  const std::vector<int>* states = nullptr;  // all of them
  double scale = 1.0;
  if (c.blocks_hold) {
    const int id = c.eigen_component[index];
    states = &c.components[id];
    const int k = static_cast<int>(states->size());
    if (k == 1) {  // v = w = e_i: dz = dA(i, i)
      const int i = (*states)[0];
      for (int j = 0; j < num_tunables(); ++j) {
        for (const auto& entry : c.da_entries[j]) {
          if (entry.row == i && entry.col == i) dz(j) += entry.value;
        }
      }
      return true;
    }
    if (c.block_hessenberg.size() < c.components.size()) {
      c.block_hessenberg.resize(c.components.size());
    }
    ModelCache::BlockHessenberg& bh = c.block_hessenberg[id];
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
  for (int j = 0; j < num_tunables(); ++j) {
    double re = 0.0, im = 0.0;
    for (const auto& entry : c.da_entries[j]) {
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

void GoalContext::step_functional_gradient(int model, int input,
                                           const std::vector<OutputWeights>& terms,
                                           Eigen::Ref<Eigen::VectorXd> gradient) {
  const ClosedLoopModel& loop = closed_loop(model, true);
  const StepSimulation& sim = step(model, input);
  const StateSpace& sys = loop.system;
  const int n = sys.num_states();
  const int steps = union_steps_;
  gradient.setZero();
  if (n == 0) {
    // Static loop: only D matters.
    for (const auto& t : terms) {
      const double sum = t.weights.sum();
      for (int j = 0; j < num_tunables(); ++j) {
        gradient(j) += loop.derivatives.derivatives[j].dd(t.row, input) * sum;
      }
    }
    return;
  }
  ++stats_.adjoint_passes;
  ModelCache& c = *models_[model];
  c.rows.clear();
  for (const auto& t : terms) c.rows.push_back(t.row);
  observe(c, sys, c.rows);
  if (cover_gradient(c, loop, input, c.rows)) step(model, input);
  restrict_adjoint(c, loop, input, sim.states);
  select_adjoint_block(c, sim.states);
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
    c.lambda_sub.row(i) = lambda_.row(c.observed_pos[c.da_rows[c.sel_rows[i]]]).segment(1, steps);
  }
  c.x_sub.resize(nc, steps);
  for (int i = 0; i < nc; ++i) {
    c.x_sub.row(i) = sim.x.row(c.reached_pos[c.da_cols[c.sel_cols[i]]]).head(steps);
  }
  c.g_sub.noalias() = c.lambda_sub * c.x_sub.transpose();
  vec_a_ = lambda_.middleCols(1, steps).rowwise().sum();
  for (int j = 0; j < num_tunables(); ++j) {
    const RealizationDerivative& d = loop.derivatives.derivatives[j];
    gradient(j) = sparse_inner(c.da_entries[j], c.g_sub, c.sub_row_sel, c.sub_col_sel) +
                  dot_on(d.db.col(input), c.observed, vec_a_);
  }
  for (const auto& t : terms) {
    const int len = static_cast<int>(std::min<Eigen::Index>(t.weights.size(), steps + 1));
    vec_b_.noalias() = sim.x.leftCols(len) * t.weights.head(len);
    const double sum = t.weights.head(len).sum();
    for (int j = 0; j < num_tunables(); ++j) {
      const RealizationDerivative& d = loop.derivatives.derivatives[j];
      gradient(j) += dot_on(d.dc.row(t.row), sim.states, vec_b_) + d.dd(t.row, input) * sum;
    }
  }
}

void GoalContext::step_sample_gradients(int model, int input, int row,
                                        const std::vector<int>& samples,
                                        Eigen::MatrixXd& gradients) {
  const ClosedLoopModel& loop = closed_loop(model, true);
  const StepSimulation& sim = step(model, input);
  const StateSpace& sys = loop.system;
  const int n = sys.num_states();
  const int np = num_tunables();
  gradients.setZero(np, static_cast<Eigen::Index>(samples.size()));
  int kmax = 0;
  for (int k : samples) {
    if (k < 0 || k > union_steps_) {
      throw InputError(fmt::format("goal context: sample {} outside 0..{}", k, union_steps_));
    }
    kmax = std::max(kmax, k);
  }
  ++stats_.adjoint_passes;
  ModelCache& c = *models_[model];
  c.rows.assign(1, row);
  observe(c, sys, c.rows);
  if (cover_gradient(c, loop, input, c.rows)) step(model, input);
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
  restrict_adjoint(c, loop, input, sim.states);
  select_adjoint_block(c, sim.states);
  const int no = static_cast<int>(c.observed.size());
  lambda_.resize(no, kmax);
  for (int p = 0; p < no; ++p) lambda_(p, 0) = sys.c()(row, c.observed[p]);
  for (int i = 1; i < kmax; ++i) {
    small_matvec(c.at_observed, lambda_.col(i - 1).data(), lambda_.col(i).data());
  }
  const int nr = static_cast<int>(c.sel_rows.size()), nc = static_cast<int>(c.sel_cols.size());
  c.lambda_sub.resize(nr, kmax);
  for (int i = 0; i < nr; ++i) {
    c.lambda_sub.row(i) = lambda_.row(c.observed_pos[c.da_rows[c.sel_rows[i]]]).head(kmax);
  }
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const int k = samples[s];
    if (k == 0) continue;
    // G = sum_{i<k} mu_i x_{k-1-i}^T, on the kept part of dA's sub-block.
    c.x_sub.resize(nc, k);
    for (int i = 0; i < k; ++i) {
      for (int q = 0; q < nc; ++q) c.x_sub(q, i) = sim.x(c.reached_pos[c.da_cols[c.sel_cols[q]]], k - 1 - i);
    }
    c.g_sub.noalias() = c.lambda_sub.leftCols(k) * c.x_sub.transpose();
    vec_a_ = lambda_.leftCols(k).rowwise().sum();
    for (int j = 0; j < np; ++j) {
      const RealizationDerivative& d = loop.derivatives.derivatives[j];
      gradients(j, s) += sparse_inner(c.da_entries[j], c.g_sub, c.sub_row_sel, c.sub_col_sel) +
                         dot_on(d.db.col(input), c.observed, vec_a_);
    }
  }
}

bool GoalContext::step_final_value(int model, int input, int row, double& value,
                                   Eigen::VectorXd* gradient) {
  const ClosedLoopModel& loop = closed_loop(model, gradient != nullptr);
  eigen(model);
  ModelCache& c = *models_[model];
  if (input < 0 || input >= num_union_inputs()) {
    throw InputError(fmt::format("goal context: time-domain input index {} out of range", input));
  }
  if (gradient != nullptr) gradient->setZero(num_tunables());
  if (!c.stable) return false;
  const StateSpace& sys = loop.system;
  const int n = sys.num_states();
  if (n == 0) {
    value = sys.d()(row, input);
    if (gradient != nullptr) {
      for (int j = 0; j < num_tunables(); ++j) {
        (*gradient)(j) = loop.derivatives.derivatives[j].dd(row, input);
      }
    }
    return true;
  }
  // x_ss = (I - A)^-1 b is zero outside the reachable states; on them it
  // solves the reachable block.
  ensure_reach(model, input);
  ModelCache::Reach& r = c.reach[input];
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
    c.rows.assign(1, row);
    observe(c, sys, c.rows);
    restrict_adjoint(c, loop, input, states);
    select_adjoint_block(c, states);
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
    for (int j = 0; j < num_tunables(); ++j) {
      const RealizationDerivative& d = loop.derivatives.derivatives[j];
      double mu_da_x = 0.0;  // mu^T dA x_ss over dA's nonzero entries
      for (const auto& e : c.da_entries[j]) {
        const int p = c.observed_pos[e.row], q = c.reached_pos[e.col];
        if (p >= 0 && q >= 0) mu_da_x += e.value * mu(p) * vec_b_(q);
      }
      (*gradient)(j) = dot_on(d.dc.row(row), states, vec_b_) + d.dd(row, input) + mu_da_x +
                       dot_on(d.db.col(input), c.observed, mu);
    }
  }
  return true;
}

}  // namespace aerotune
