#include "aerotune/tune/tune_options.hpp"

#include <fmt/format.h>

#include <cmath>

namespace aerotune {

namespace {

template <typename Enum, std::size_t N>
bool parse_name(const std::string& name, const std::pair<Enum, const char*> (&table)[N],
                Enum* out) {
  for (const auto& entry : table) {
    if (name == entry.second) {
      *out = entry.first;
      return true;
    }
  }
  return false;
}

template <typename Enum, std::size_t N>
const char* name_of(Enum value, const std::pair<Enum, const char*> (&table)[N]) {
  for (const auto& entry : table) {
    if (entry.first == value) return entry.second;
  }
  return "unknown";
}

template <typename Enum, std::size_t N>
std::vector<std::string> names_of(const std::pair<Enum, const char*> (&table)[N]) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.emplace_back(entry.second);
  return names;
}

const std::pair<TuneBackend, const char*> kBackends[] = {{TuneBackend::kNlopt, "nlopt"},
                                                         {TuneBackend::kIpopt, "ipopt"}};
const std::pair<NloptAlgorithm, const char*> kAlgorithms[] = {{NloptAlgorithm::kSlsqp, "slsqp"},
                                                              {NloptAlgorithm::kCcsaq, "ccsaq"}};
const std::pair<ParameterScaling, const char*> kScalings[] = {{ParameterScaling::kAuto, "auto"},
                                                              {ParameterScaling::kLinear, "linear"}};
const std::pair<EvaluationErrorPolicy, const char*> kPolicies[] = {
    {EvaluationErrorPolicy::kFail, "fail"}, {EvaluationErrorPolicy::kSkipStart, "skip-start"}};

}  // namespace

const char* to_string(TuneBackend backend) { return name_of(backend, kBackends); }
const char* to_string(NloptAlgorithm algorithm) { return name_of(algorithm, kAlgorithms); }
const char* to_string(ParameterScaling scaling) { return name_of(scaling, kScalings); }
const char* to_string(EvaluationErrorPolicy policy) { return name_of(policy, kPolicies); }

bool parse_tune_backend(const std::string& name, TuneBackend* backend) {
  return parse_name(name, kBackends, backend);
}
bool parse_nlopt_algorithm(const std::string& name, NloptAlgorithm* algorithm) {
  return parse_name(name, kAlgorithms, algorithm);
}
bool parse_parameter_scaling(const std::string& name, ParameterScaling* scaling) {
  return parse_name(name, kScalings, scaling);
}
bool parse_evaluation_error_policy(const std::string& name, EvaluationErrorPolicy* policy) {
  return parse_name(name, kPolicies, policy);
}
std::vector<std::string> tune_backend_names() { return names_of(kBackends); }
std::vector<std::string> nlopt_algorithm_names() { return names_of(kAlgorithms); }

bool validate(const TuneOptions& o, std::string* message) {
  std::string error;
  const auto fail = [&](const std::string& what) {
    if (error.empty()) error = "tune options: " + what;
  };
  const auto positive = [&](const char* name, double value) {
    if (!(std::isfinite(value) && value > 0.0)) {
      fail(fmt::format("{} = {} violates 0 < {} < inf", name, value, name));
    }
  };
  if (o.backend != TuneBackend::kNlopt && o.backend != TuneBackend::kIpopt) {
    fail("backend is not one of nlopt, ipopt");
  }
  if (o.nlopt_algorithm != NloptAlgorithm::kSlsqp && o.nlopt_algorithm != NloptAlgorithm::kCcsaq) {
    fail("nlopt_algorithm is not one of slsqp, ccsaq");
  }
  if (o.starts < 1) fail(fmt::format("starts = {} violates starts >= 1", o.starts));
  if (!(o.active_bound_tolerance >= 0.0 && o.active_bound_tolerance < 0.5)) {
    fail(fmt::format("active_bound_tolerance = {} violates 0 <= active_bound_tolerance < 0.5",
                     o.active_bound_tolerance));
  }
  if (o.threads < 0) fail(fmt::format("threads = {} violates threads >= 0 (0: all cores)", o.threads));
  if (o.max_iterations < 1) {
    fail(fmt::format("max_iterations = {} violates max_iterations >= 1", o.max_iterations));
  }
  if (o.max_evaluations < 2) {
    fail(fmt::format("max_evaluations = {} violates max_evaluations >= 2 (the start point and "
                     "one step)",
                     o.max_evaluations));
  }
  if (!(std::isfinite(o.max_time_in_seconds) && o.max_time_in_seconds >= 0.0)) {
    fail(fmt::format("max_time_in_seconds = {} violates 0 <= max_time_in_seconds < inf (0: no "
                     "limit)",
                     o.max_time_in_seconds));
  }
  positive("function_tolerance", o.function_tolerance);
  positive("parameter_tolerance", o.parameter_tolerance);
  positive("optimality_tolerance", o.optimality_tolerance);
  if (!(std::isfinite(o.soft_tolerance) && o.soft_tolerance >= 0.0)) {
    fail(fmt::format("soft_tolerance = {} violates 0 <= soft_tolerance < inf (0: off)",
                     o.soft_tolerance));
  }
  if (o.soft_tolerance_window < 1) {
    fail(fmt::format("soft_tolerance_window = {} violates soft_tolerance_window >= 1",
                     o.soft_tolerance_window));
  }
  if (!(std::isfinite(o.feasibility_tolerance) && o.feasibility_tolerance >= 0.0 &&
        o.feasibility_tolerance < 1.0)) {
    fail(fmt::format("feasibility_tolerance = {} violates 0 <= feasibility_tolerance < 1",
                     o.feasibility_tolerance));
  }
  if (o.scaling != ParameterScaling::kAuto && o.scaling != ParameterScaling::kLinear) {
    fail("scaling is not one of auto, linear");
  }
  positive("unbounded_sample_half_width", o.unbounded_sample_half_width);
  if (!(o.log_floor_fraction > 0.0 && o.log_floor_fraction < 1.0)) {
    fail(fmt::format("log_floor_fraction = {} violates 0 < log_floor_fraction < 1",
                     o.log_floor_fraction));
  }
  if (!(o.start_spread > 0.0 && o.start_spread <= 1.0)) {
    fail(fmt::format("start_spread = {} violates 0 < start_spread <= 1", o.start_spread));
  }
  if (std::isnan(o.ipopt_epigraph_lower_bound) || o.ipopt_epigraph_lower_bound == HUGE_VAL) {
    fail(fmt::format("ipopt_epigraph_lower_bound = {} violates -inf <= "
                     "ipopt_epigraph_lower_bound < inf",
                     o.ipopt_epigraph_lower_bound));
  }
  if (o.evaluation_errors != EvaluationErrorPolicy::kFail &&
      o.evaluation_errors != EvaluationErrorPolicy::kSkipStart) {
    fail("evaluation_errors is not one of fail, skip-start");
  }
  if (message != nullptr) *message = error;
  return error.empty();
}

}  // namespace aerotune
