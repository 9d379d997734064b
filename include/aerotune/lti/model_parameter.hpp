// A named physical parameter of a model (a stability derivative, a time
// constant): its value, its physical bounds, and what is known of its
// uncertainty (a range, or a standard deviation such as a Cramér-Rao
// bound). The parametric model (parametric_state_space.hpp) evaluates its
// matrices from these; tuning, Monte Carlo analysis and fitting read the
// uncertainty and the flags. Schema in a model file: docs/model-format.md.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace aerotune {

enum class UncertaintyKind {
  kNone,    // known exactly (or treated so)
  kRange,   // somewhere in [lower, upper], every value alike (sampled uniformly)
  kNormal,  // normal about the value with standard deviation `sd`, truncated to the bounds
};

struct ParameterUncertainty {
  UncertaintyKind kind = UncertaintyKind::kNone;
  // kRange: the range. kNormal: value -+ box_sigmas sd, clipped to the
  // parameter's bounds: the box a worst-case search covers.
  double lower = 0.0;
  double upper = 0.0;
  double sd = 0.0;          // kNormal: standard deviation, the parameter's unit
  double box_sigmas = 2.0;  // kNormal: half-width of the search box in standard deviations
};

// Which stage of an identification fit moves a free parameter: the fit to
// the frequency responses, or the output-error fit to time records that
// follows it (the couplings, in the source's order of work).
enum class FitStage { kFrequency, kTime };

struct ModelParameter {
  std::string name;         // an identifier, unique in its model
  double value = 0.0;       // nominal (or identified) value
  std::string unit;         // free text
  std::string description;
  // Physical bounds (value, samples and any fit stay inside); infinite when absent.
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  // Whether an identification fit may move it (`free: false` fixes it).
  // Tuning and analysis use `value` either way.
  bool free = true;
  FitStage stage = FitStage::kFrequency;  // `stage: time` in a file
  ParameterUncertainty uncertainty;
  std::string location;     // "file:line: parameters.NAME" where it was declared ("" in code)

  bool uncertain() const { return uncertainty.kind != UncertaintyKind::kNone; }
};

// Indices of the uncertain parameters, in declaration order.
std::vector<int> uncertain_parameter_indices(const std::vector<ModelParameter>& parameters);

// The parameters' values.
Eigen::VectorXd parameter_values(const std::vector<ModelParameter>& parameters);

// Sample `index` of the uncertain parameters for `seed`: every parameter's
// value, the uncertain ones drawn (kRange uniform on the range; kNormal
// value + sd N(0, 1), redrawn until inside the bounds). Sample k depends
// only on (seed, k): stream k of core/random.hpp, one draw per uniform and
// two per normal, the parameters in declaration order.
Eigen::VectorXd sample_parameter_values(const std::vector<ModelParameter>& parameters,
                                        std::uint64_t seed, std::uint64_t index);

}  // namespace aerotune
