// What the goals share at one parameter point: the closed loop seen in the
// frequency domain (channels on a grid and off it) and in the time domain
// (a closed-loop realisation, unit-step simulations, eigenvalues), each with
// exact derivatives with respect to the tunable parameters, computed once
// per point however many goals ask.
//
// Usage: set parameters on the Architecture, call prepare(), evaluate the
// goals. A goal registers what it needs on first use (frequency_channel,
// time_request) and reads it with the getters; the first evaluation
// allocates, later ones reuse the storage. Derivatives are with respect to
// tunables() (Architecture::tunable_parameters() at construction), in
// physical units.
//
// Thread safety: none; one Architecture copy and one GoalContext per thread.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/goals/bound_profile.hpp"
#include "aerotune/lti/frequency_grid.hpp"
#include "aerotune/lti/peak_search.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune {

struct GoalContextOptions {
  FrequencyGridOptions grid;
  // Refinement of frequency-domain peaks on the exact response (see
  // peak_search.hpp). The value error of a refined peak is second order in
  // the frequency tolerance; its gradient error is first order, hence the
  // tight default.
  PeakSearchOptions peak_search;
  // A goal keeping its K largest peaks per channel refines the K +
  // refine_extra largest local grid peaks; the others cannot become one of
  // the K unless refinement lifts a peak above larger grid peaks, which
  // needs a resonance much narrower than the grid spacing. >= 0.
  int refine_extra = 2;
  // Refine every local grid peak (slower, for checks).
  bool refine_all_peaks = false;
  // A channel's largest grid peak is always refined; a smaller candidate
  // only when its grid value is at least refine_fraction times the largest
  // (dimensionless, in [0, 1]; 0 refines every candidate). An unrefined
  // piece is the value at its grid frequency: smooth, with an exact
  // gradient, below the true local maximum by the grid's rounding.
  double refine_fraction = 0.5;
  // Memoised single-frequency evaluations per channel and model, >= 1.
  int memo_size = 8;
  // The closed-loop poles around a plant of at least
  // LoopPoles::kWorthwhileStates modal states from the loop's small
  // determinant (lti/loop_poles.hpp, O(n) per pole); false: the dense QR
  // iteration on the closed loop always (the path the tests check it by).
  bool structured_poles = true;
};

// The closed loop of one model between the time-domain union signals.
struct ClosedLoopModel {
  StateSpace system;
  ClosedLoopDerivatives derivatives;  // wrt GoalContext::tunables(), when computed
};

// A unit step on one union input at k = 0, samples k = 0..steps. Column k
// of y holds the union outputs y_k = C x_k + D e_input for the outputs some
// time request pairs with this input; the other rows are NaN (not
// simulated). Only the states the input reaches that a requested output
// depends on are simulated (widened where a gradient needs more): row i of
// x is state states[i], column k its value x_k.
struct StepSimulation {
  std::vector<int> states;  // simulated states, ascending
  Eigen::MatrixXd x;        // states.size() x (steps + 1)
  Eigen::MatrixXd y;        // union outputs x (steps + 1)
};

// Eigenvalues of a model's closed-loop state matrix.
struct ClosedLoopEigen {
  Eigen::VectorXcd values;  // z of the discrete A
};

// Weights of a linear functional J = sum_k w(k) y_row(k) of a step
// simulation's outputs (for adjoint gradients).
struct OutputWeights {
  int row = 0;              // union output row
  Eigen::VectorXd weights;  // per sample k = 0..steps (shorter: the rest are 0)
};

// Work counters since construction, for benchmarks and reports.
struct GoalContextStats {
  long long grid_sweeps = 0;             // whole-grid evaluations of the frequency channels
  long long point_evaluations = 0;       // single-frequency evaluations (memo misses)
  long long derivative_evaluations = 0;  // single-frequency evaluations with derivatives
  long long closed_loops = 0;            // closed-loop realisations built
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

  const Architecture& architecture() const;
  const GoalContextOptions& options() const;
  const std::vector<int>& tunables() const;
  int num_tunables() const { return static_cast<int>(tunables().size()); }
  const std::vector<double>& grid_rad_s() const;
  double sample_time() const { return architecture().sample_time(); }

  // Invalidates every cached result: call after changing parameters.
  void prepare();
  long long version() const;  // prepare() calls so far
  const GoalContextStats& stats() const;

  // --- Frequency domain -------------------------------------------------
  // A channel: the closed-loop transfer from an injection at `input` to the
  // measured `output` (see Architecture), every loop closed. Registered on
  // first use; InputError for unknown signal names.
  int frequency_channel(const std::string& input, const std::string& output);
  int num_frequency_channels() const;
  std::string frequency_channel_name(int channel) const;  // "input -> output"
  // (input, output) of a channel: registering these on another context, in
  // channel order, before its goals evaluate gives it the same channels and
  // one grid sweep of their union instead of one per goal that adds some.
  std::pair<std::string, std::string> frequency_channel_signals(int channel) const;
  // The channel of model `model` at every grid point: column[k], valid until
  // the next prepare() or new channel.
  const std::complex<double>* grid_column(int channel, int model);
  std::complex<double> grid_value(int channel, int model, int k);
  // 1 / B(w_k) (linear) at every grid point, B the profile's formula of the
  // segment the point lies in (a point on a breakpoint: the segment below).
  const std::vector<double>& inverse_bound_on_grid(const BoundProfile& profile);
  // At any w (rad/s, in (0, Nyquist]); a grid frequency reads the grid.
  std::complex<double> value_at(int channel, int model, double w_rad_s);
  // Value and derivatives wrt tunables() at w.
  void derivatives_at(int channel, int model, double w_rad_s, std::complex<double>& value,
                      Eigen::VectorXcd& gradient);

  // The closed loop on the grid that the channels are read from, whose
  // plant responses another evaluator of the architecture may share
  // (ClosedLoopFrequencyResponse's plant_source); nullptr until a channel
  // has been read on the grid. Valid until the next new channel.
  const ClosedLoopFrequencyResponse* grid_response() const;

  // --- Time domain ------------------------------------------------------
  // Registers time-domain signals and a horizon (samples after the step,
  // >= 1); returns a handle. A step on any of the inputs yields every one of
  // the outputs; ask for only the pairs needed (one request per loop), since
  // a step simulates only what its requested outputs depend on.
  int time_request(const std::vector<std::string>& inputs,
                   const std::vector<std::string>& outputs, int steps);
  // The requests so far (handles 0 .. n-1) and a request's signal names:
  // registering these on another context, in handle order and with
  // union_steps(), before its goals evaluate gives it the same union at
  // once, so that its steps are simulated once, not once per goal that
  // widens the union.
  int num_time_requests() const;
  void time_request_signals(int handle, std::vector<std::string>& inputs,
                            std::vector<std::string>& outputs) const;
  // Union indices of a request's signals.
  const std::vector<int>& time_inputs(int handle) const;
  const std::vector<int>& time_outputs(int handle) const;
  int union_steps() const;
  int num_union_inputs() const;
  int num_union_outputs() const;

  // The union closed loop of `model` (with derivatives when asked).
  const ClosedLoopModel& closed_loop(int model, bool derivatives);
  // Unit step on union input `input` (index), union_steps() samples.
  const StepSimulation& step(int model, int input);
  // Eigenvalues of the closed-loop A, and d z / d tunables of eigenvalue
  // `index` (z' = w^H A' v / (w^H v)); false (gradient zero) for a
  // defective or nearly repeated eigenvalue.
  const ClosedLoopEigen& eigen(int model);
  bool eigenvalue_derivative(int model, int index, Eigen::VectorXcd& dz);

  // Gradient wrt tunables() of J = sum_{o, k} w_o(k) y_o(k) for the unit step
  // on union input `input` of `model`: one adjoint pass.
  void step_functional_gradient(int model, int input, const std::vector<OutputWeights>& terms,
                                Eigen::Ref<Eigen::VectorXd> gradient);
  // gradients.col(s) = d y_row(samples[s]) / d tunables for the step on `input`.
  void step_sample_gradients(int model, int input, int row, const std::vector<int>& samples,
                             Eigen::MatrixXd& gradients);
  // Steady state of union output `row` for a unit step on `input`,
  // C (I - A)^-1 B + D, and its gradient (when `gradient` is non-null).
  // False when the closed loop is not stable or I - A is singular.
  bool step_final_value(int model, int input, int row, double& value,
                        Eigen::VectorXd* gradient);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aerotune
