// Worst-case tuning over uncertain model parameters (after MATLAB systune's
// handling of uncertain real parameters): tune on the spec's models; then
// search each `uncertainty: worst-case` model's uncertainty box for the
// parameter values that make the worst hard goal largest, by local
// maximisation from every vertex of the box and seeded random points in
// it; if a hard goal is violated there by more than the tolerance, add
// that model to the set and tune again (from the last design); repeat
// until the search finds no such point. The search's gradient with
// respect to the model parameters is by central finite differences of the
// hard goals' value on the box (few parameters: 2 p evaluations).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"

namespace aerotune {

struct WorstCaseOptions {
  // Tune-and-search rounds at most (>= 1); the last round's tune is kept
  // even when its search still finds a violation (`converged` false).
  int max_rounds = 6;
  // A worst point whose largest hard value exceeds 1 + violation_tolerance
  // is added to the model set (dimensionless, > 0).
  double violation_tolerance = 1e-3;
  // Seeded random start points in the box besides its vertices (>= 0).
  int random_points = 8;
  // Local maximisations (NLopt SLSQP in the box scaled to [0, 1]^p) from
  // that many of the best start points (>= 1), each at most
  // search_evaluations evaluations of the hard goals with gradient.
  int local_searches = 3;
  int search_evaluations = 30;
  // Central-difference step, as a fraction of each parameter's box width.
  double gradient_step = 1e-4;
  // Box vertices are used when there are at most 2^max_vertex_parameters
  // of them; otherwise random points alone.
  int max_vertex_parameters = 6;
  std::uint64_t seed = 1;
  // Threads of the search (the tunes use TuneOptions::threads); 0 = every
  // core. Never changes the result.
  int threads = 0;
};

bool validate(const WorstCaseOptions& options, std::string* message);

// The worst point a round's search found on one uncertain model.
struct WorstCasePoint {
  int model = -1;          // index into the spec's models
  Eigen::VectorXd values;  // every parameter of that model
  double hard = 0.0;       // largest hard goal value there
  std::string goal;        // which goal
  int evaluations = 0;     // hard-goal evaluations the search spent (values and differences)
};

struct WorstCaseRound {
  TuneSummary summary;     // the round's tune (on the model set of the round)
  int models = 0;          // models tuned on this round
  WorstCasePoint worst;    // the worst point found after it (over every searched model)
  bool added = false;      // whether it was added to the set for the next round
};

struct WorstCaseResult {
  TuneResult result;                // the final round's tune
  std::vector<WorstCaseRound> rounds;
  // The models added (each `<name>-worst-<round>`, the sampled model at its
  // worst point), in order.
  std::vector<SpecModel> added;
  bool converged = false;  // the last search found no violation above the tolerance
  double time_s = 0.0;
};

// The spec's models with `uncertainty: worst-case`.
std::vector<int> worst_case_models(const TuningSpec& spec);

// The largest hard goal value on spec.models[model] at `values` with the
// architecture parameters `parameters` (and the goal that attains it).
double worst_hard_value(const TuningSpec& spec, int model, const Eigen::VectorXd& values,
                        const Eigen::VectorXd& parameters, std::string* goal = nullptr);

// Searches spec.models[model]'s uncertainty box for the largest hard value
// at `parameters`.
WorstCasePoint search_worst_case(const TuningSpec& spec, int model,
                                 const Eigen::VectorXd& parameters,
                                 const WorstCaseOptions& options);

// Tunes as described above (TuneOptions from spec.tuning and `tune`). The
// spec must have a worst-case model (InputError otherwise).
WorstCaseResult tune_worst_case(const TuningSpec& spec, const TuneOptions& tune,
                                const WorstCaseOptions& options,
                                const std::function<void(const WorstCaseRound&)>& round_done = {});

// The spec on its own models and `added` (the architecture and goals a
// worst-case design is analysed with).
TuningSpec with_models(const TuningSpec& spec, const std::vector<SpecModel>& added);

}  // namespace aerotune
