// The evaluation state the goals share: the architecture (at its current
// parameters), the frequency grid, and caches of everything several goals
// need at one parameter point.
//
// - Frequency domain: goals ask for SISO channels (input signal -> output
//   signal). Every channel of every model is evaluated on the whole grid in
//   one sweep of one ClosedLoopFrequencyResponse between the union of the
//   channels' inputs and outputs, once per parameter point, at first use
//   (one union request costs about what one 4x4 request does: the
//   controller blocks dominate). Refinement and gradients at other
//   frequencies use a single-channel evaluator per (channel, model),
//   restricted to that model, about half the cost of evaluating every
//   model and channel; their results are memoised per frequency.
// - Time domain: one closed-loop state space per model between the union of
//   every goal's time-domain inputs and outputs, with its exact parameter
//   derivatives; unit-step simulations of it; its eigen-decomposition.
//   Gradients of time-domain functionals come from adjoint (backward) passes
//   over the stored simulation: one pass per objective, then
//   <dA, sum_k lambda_{k+1} x_k^T> per parameter, one matrix product.
//   Simulations run on the states the input reaches, adjoints on the states
//   that reach the outputs (from the closed loop's nonzero pattern at the
//   current parameters; the other states' values or adjoints are exactly
//   zero): on the reference loop a yaw command reaches 9 of 34 states.
//
// Usage: set parameters on the Architecture, call prepare(), evaluate the
// goals. Requests are registered by the goals on first use (the first
// evaluation allocates; later ones reuse the storage). Derivatives are with
// respect to Architecture::tunable_parameters() (at construction), in
// physical units.
//
// Thread safety: none; use one Architecture copy and one GoalContext per thread.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/goals/bound_profile.hpp"
#include "aerotune/lti/peak_search.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune {

struct FrequencyGridOptions {
  // Lowest grid frequency (Hz), > 0.
  double from_hz = 0.01;
  // Highest grid frequency (Hz), in (from_hz, Nyquist = 0.5/Ts). 0 means
  // "just below Nyquist": nyquist_fraction * 0.5 / Ts.
  double to_hz = 0.0;
  // Where the default grid ends, as a fraction of Nyquist, in (0, 1).
  double nyquist_fraction = 0.999;
  // Number of log-spaced points from from_hz to the end (both included), >= 2.
  int points = 400;
};

struct GoalContextOptions {
  FrequencyGridOptions grid;
  // Refinement of frequency-domain peaks on the exact response (see
  // peak_search.hpp). The value error of a refined peak is second order in
  // the frequency tolerance; its gradient error is first order, hence the
  // tight default.
  PeakSearchOptions peak_search;
  // A frequency-domain goal keeping its K largest peaks per channel refines
  // the K + refine_extra largest local grid peaks (by grid value); the others
  // cannot become one of the K unless refinement lifts a peak above larger
  // grid peaks, which needs a resonance much narrower than the grid spacing.
  // >= 0.
  int refine_extra = 2;
  // Refine every local grid peak (slower, for checks).
  bool refine_all_peaks = false;
  // A channel's largest grid peak is always refined; a smaller candidate
  // only when its grid value is at least refine_fraction times that
  // largest one (dimensionless, in [0, 1]; 0 refines every candidate).
  // An unrefined piece is the value at its grid frequency, a smooth
  // function with an exact gradient, below the true local maximum by the
  // grid's rounding; it is far from deciding the channel's maximum.
  double refine_fraction = 0.5;
  // Memoised single-frequency evaluations per channel and model (most
  // recent frequencies), >= 1.
  int memo_size = 8;
};

// The closed loop of one model between the time-domain union signals.
struct ClosedLoopModel {
  StateSpace system;
  ClosedLoopDerivatives derivatives;  // wrt GoalContext::tunables(), when computed
};

// A unit-step simulation: step on one union input at k = 0, samples
// k = 0..steps (both ends). Column k of y holds the union outputs
// y_k = C x_k + D e_input for the outputs some time request pairs with
// this input; the other rows are NaN (not simulated). Only the states that
// the input reaches and a requested output depends on are simulated (a
// state the input does not reach stays exactly zero; one no requested
// output depends on does not matter to them), widened where a gradient
// needs more: row i of x is state states[i], column k its value x_k
// (before the update).
struct StepSimulation {
  std::vector<int> states;  // simulated states, ascending
  Eigen::MatrixXd x;        // states.size() x (steps + 1)
  Eigen::MatrixXd y;        // union outputs x (steps + 1)
};

// Eigenvalues of a model's closed-loop state matrix.
struct ClosedLoopEigen {
  Eigen::VectorXcd values;  // eigenvalues z of A (discrete)
};

// Weights of a linear functional J = sum_k w(k) y_row(k) of a step
// simulation's outputs (for adjoint gradients).
struct OutputWeights {
  int row = 0;              // union output row
  Eigen::VectorXd weights;  // per sample k = 0..steps (shorter: the rest are 0)
};

// Work counters since construction, for benchmarks and reports.
struct GoalContextStats {
  long long grid_sweeps = 0;             // whole-grid evaluations of a frequency request
  long long point_evaluations = 0;       // single-frequency evaluations (refinement), memo misses
  long long derivative_evaluations = 0;  // single-frequency evaluations with derivatives
  long long closed_loops = 0;            // closed-loop state spaces built (with derivatives or not)
  long long simulations = 0;             // step simulations
  long long adjoint_passes = 0;          // backward passes for time-domain gradients
};

class GoalContext {
 public:
  // Throws InputError for invalid options (naming the field).
  explicit GoalContext(const Architecture& architecture, const GoalContextOptions& options = {});
  ~GoalContext();
  GoalContext(const GoalContext&) = delete;
  GoalContext& operator=(const GoalContext&) = delete;

  const Architecture& architecture() const { return architecture_; }
  const GoalContextOptions& options() const { return options_; }
  // Architecture::tunable_parameters() at construction: the gradient order.
  const std::vector<int>& tunables() const { return tunables_; }
  int num_tunables() const { return static_cast<int>(tunables_.size()); }
  const std::vector<double>& grid_rad_s() const { return grid_; }
  double sample_time() const { return architecture_.sample_time(); }

  // Invalidates every cached result: call after changing parameters.
  void prepare();
  // Number of prepare() calls so far.
  long long version() const { return version_; }
  const GoalContextStats& stats() const { return stats_; }

  // --- Frequency domain -------------------------------------------------
  // A channel: the closed-loop transfer from an injection at `input` to the
  // measured `output` (see Architecture), every loop closed. Registered on
  // first use; InputError for unknown signal names.
  int frequency_channel(const std::string& input, const std::string& output);
  int num_frequency_channels() const { return static_cast<int>(channels_.size()); }
  // "input -> output", for messages.
  std::string frequency_channel_name(int channel) const;
  // Model `model`'s channel at grid point k. The first call after prepare()
  // (or after new channels) evaluates every channel of every model on the
  // whole grid in one sweep (one ClosedLoopFrequencyResponse between the
  // union of the channels' inputs and outputs: the controller blocks are
  // evaluated once per grid point for all channels and models).
  std::complex<double> grid_value(int channel, int model, int k);
  // The same for every grid point at once, in place: column[k] =
  // grid_value(channel, model, k), valid until the next parameter change or
  // new channel.
  const std::complex<double>* grid_column(int channel, int model);
  // 1 / B(w_k) (linear) at every grid point, B the profile's formula of the
  // segment the point lies in (a point on a breakpoint: the segment below).
  // Cached per distinct profile for the life of the context.
  const std::vector<double>& inverse_bound_on_grid(const BoundProfile& profile);
  // At any frequency w (rad/s, in (0, Nyquist]; a grid frequency reads the
  // grid). Off the grid it evaluates only this channel of this model (a
  // single-channel evaluator restricted to the model), and memoises the
  // last memo_size frequencies.
  std::complex<double> value_at(int channel, int model, double w_rad_s);
  // Value and derivatives wrt tunables() at w (same single-channel
  // evaluator), memoised for the last few frequencies.
  void derivatives_at(int channel, int model, double w_rad_s, std::complex<double>& value,
                      Eigen::VectorXcd& gradient);

  // --- Time domain ------------------------------------------------------
  // Registers time-domain signals and a horizon (samples after the step,
  // >= 1); returns a handle. The union grows on first use of new signals.
  // A step on any of the inputs yields every one of the outputs; ask for
  // only the pairs needed (one request per loop), since a step simulates
  // only what its requested outputs depend on.
  int time_request(const std::vector<std::string>& inputs,
                   const std::vector<std::string>& outputs, int steps);
  // Union indices of a request's signals.
  const std::vector<int>& time_inputs(int handle) const;
  const std::vector<int>& time_outputs(int handle) const;
  int union_steps() const { return union_steps_; }
  int num_union_inputs() const { return static_cast<int>(union_inputs_.size()); }
  int num_union_outputs() const { return static_cast<int>(union_outputs_.size()); }

  // The union closed loop of `model` (with derivatives wrt tunables() when asked).
  const ClosedLoopModel& closed_loop(int model, bool derivatives);
  // Unit step on union input `input` (index), union_steps() samples.
  const StepSimulation& step(int model, int input);
  // Eigenvalues of the closed-loop A.
  const ClosedLoopEigen& eigen(int model);
  // d z / d tunables of eigenvalue `index` of eigen(model).values, from its
  // right and left eigenvectors (inverse iteration): z' = w^H A' v / (w^H v).
  // Assumes a simple eigenvalue; returns false (gradient zero) when w^H v
  // vanishes (a defective or nearly repeated eigenvalue).
  bool eigenvalue_derivative(int model, int index, Eigen::VectorXcd& dz);

  // Gradient wrt tunables() of J = sum_{o, k} w_o(k) y_o(k) for the unit step
  // on union input `input` of `model`: one adjoint pass.
  void step_functional_gradient(int model, int input, const std::vector<OutputWeights>& terms,
                                Eigen::Ref<Eigen::VectorXd> gradient);
  // Gradients of single samples y_row(k) of the step on `input`, for each k
  // in `samples` (0..steps): gradients.col(s) = d y_row(samples[s]) / d tunables.
  void step_sample_gradients(int model, int input, int row, const std::vector<int>& samples,
                             Eigen::MatrixXd& gradients);
  // Steady-state value of union output `row` for a unit step on `input`,
  // C (I - A)^-1 B + D, and its gradient (when `gradient` is non-null).
  // Returns false when the closed loop is not stable (the limit does not
  // exist) or I - A is singular.
  bool step_final_value(int model, int input, int row, double& value,
                        Eigen::VectorXd* gradient);

 private:
  struct Channel;
  struct ModelCache;

  void ensure_union();
  void ensure_frequency_union();
  void ensure_grid();
  ModelCache& model_cache(int model);
  void index_derivatives(ModelCache& cache);
  // Time-domain sparsity (see the file comment): A's nonzero pattern, the
  // reachable block of one input, the co-reachable states of some output
  // rows (into cache.observed), those of them a gradient over a simulation
  // on `x_states` reads (cache.observed shrunk, with A's transposed block on
  // them), and the part of dA's sub-block an adjoint over cache.observed and
  // a simulation over `x_states` can touch.
  void ensure_pattern(ModelCache& cache, const StateSpace& sys);
  void ensure_reach(int model, int input);
  void observe(ModelCache& cache, const StateSpace& sys, const std::vector<int>& rows);
  void restrict_adjoint(ModelCache& cache, const ClosedLoopModel& loop, int input,
                        const std::vector<int>& x_states);
  void select_adjoint_block(ModelCache& cache, const std::vector<int>& x_states);
  // The simulated block of `input` (StepSimulation::states and the
  // matrices on it), from the reach and the requested outputs.
  void select_simulated(ModelCache& cache, const StateSpace& sys, int input);
  // Widens the simulated block of `input` by the states that the gradient
  // of output `rows` reads through dA and dC but A's pattern does not show
  // (a parameter at exactly 0); observe() must have run for `rows`.
  // Returns true when it widened it (the simulation must run again).
  bool cover_gradient(ModelCache& cache, const ClosedLoopModel& loop, int input,
                      const std::vector<int>& rows);

  const Architecture& architecture_;
  GoalContextOptions options_;
  std::vector<int> tunables_;
  std::vector<double> grid_;
  long long version_ = 0;
  GoalContextStats stats_;

  // Frequency domain: the union request on the grid, the channels, and
  // one-plant copies of the architecture (parameters synced by prepare()).
  std::vector<std::string> frequency_inputs_, frequency_outputs_;
  std::vector<std::unique_ptr<Channel>> channels_;
  std::unique_ptr<ClosedLoopFrequencyResponse> grid_evaluator_;
  bool frequency_union_changed_ = false;
  long long grid_version_ = -1;
  // The channels' entries of the union transfer, (output, input) per
  // channel; the sweep evaluates only these.
  std::vector<std::pair<int, int>> grid_entries_;
  Eigen::MatrixXcd grid_values_;  // (k, channel + model * channels)
  // Per model: its first single-channel evaluator, whose plant reduction
  // the model's later ones share (owned by its channel).
  std::vector<const ClosedLoopFrequencyResponse*> channel_plant_sources_;
  ClosedLoopFrequencyResponse& channel_evaluator(int channel, int model);
  struct GridBound {
    std::vector<BoundPoint> points;
    std::vector<double> inverse;
  };
  std::vector<GridBound> grid_bounds_;

  struct TimeRequest {
    std::vector<int> inputs, outputs;  // union indices
  };
  std::vector<TimeRequest> time_requests_;
  // Per union input: the union outputs requested with it, ascending.
  std::vector<std::vector<int>> input_rows_;
  std::vector<std::string> union_inputs_, union_outputs_;
  int union_steps_ = 0;
  bool union_changed_ = true;
  std::vector<std::unique_ptr<ModelCache>> models_;
  // Adjoint scratch.
  Eigen::MatrixXd lambda_;
  Eigen::VectorXd vec_a_, vec_b_;
};

}  // namespace aerotune
