#include "aerotune/uncertainty/recorded_models.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/lti/model_parameter.hpp"
#include "aerotune/uncertainty/worst_case.hpp"
#include "uncertainty/sampled_spec.hpp"

namespace aerotune {

TuningSpec with_recorded_models(const TuningSpec& spec, const GainsFile& gains,
                                const std::string& source) {
  if (gains.worst_case_models.empty()) return spec;
  std::vector<std::string> worst_case_names, model_names;
  for (const SpecModel& m : spec.models) {
    model_names.push_back(m.name);
    if (m.worst_case) worst_case_names.push_back(m.name);
  }
  std::vector<SpecModel> added;
  for (std::size_t r = 0; r < gains.worst_case_models.size(); ++r) {
    const ModelSampleRecord& record = gains.worst_case_models[r];
    const std::string where = record.location.empty()
                                  ? fmt::format("{}: worst_case_models[{}]", source, r)
                                  : record.location;
    int of = -1;
    for (std::size_t m = 0; m < spec.models.size(); ++m) {
      if (spec.models[m].worst_case && spec.models[m].name == record.of) of = static_cast<int>(m);
    }
    if (of < 0) {
      throw InputError(fmt::format(
          "{}.of: '{}' is not a model of the spec with uncertainty: worst-case{} (was the file "
          "tuned with another spec?)",
          where, record.of, did_you_mean(record.of, worst_case_names)));
    }
    for (const std::string& name : model_names) {
      if (name == record.name) {
        throw InputError(fmt::format("{}.name: '{}' is already the name of a model", where, name));
      }
    }
    const ParametricStateSpace& parametric = *spec.models[of].model.parametric;
    const std::vector<ModelParameter>& parameters = parametric.parameters();
    std::vector<std::string> uncertain;
    for (const int i : uncertain_parameter_indices(parameters)) uncertain.push_back(parameters[i].name);
    Eigen::VectorXd values = parametric.values();
    for (const auto& [name, value] : record.values) {
      int index = -1;
      for (std::size_t i = 0; i < parameters.size(); ++i) {
        if (parameters[i].name == name && parameters[i].uncertain()) index = static_cast<int>(i);
      }
      if (index < 0) {
        throw InputError(fmt::format("{}.values.{}: model '{}' has no uncertain parameter '{}'{}",
                                     where, name, record.of, name, did_you_mean(name, uncertain)));
      }
      // The box a worst-case search covers (for a normal, value -+ box_sigmas sd
      // within the bounds): a point found in it reads back inside it.
      const double lower = parameters[index].uncertainty.lower;
      const double upper = parameters[index].uncertainty.upper;
      const double slack = 1e-9 * std::max(1.0, std::max(std::abs(lower), std::abs(upper)));
      if (!(value >= lower - slack && value <= upper + slack)) {
        throw InputError(fmt::format("{}.values.{}: {} is outside the uncertainty box [{}, {}] of "
                                     "model '{}'",
                                     where, name, value, lower, upper, record.of));
      }
      values[index] = value;
    }
    SpecModel m = uncertainty_detail::model_at(spec, of, values);
    m.name = record.name;
    model_names.push_back(m.name);
    added.push_back(std::move(m));
  }
  return with_models(spec, added);
}

}  // namespace aerotune
