#include "uncertainty/sampled_spec.hpp"

#include <algorithm>
#include <utility>
#include <variant>

namespace aerotune::uncertainty_detail {

namespace {

const GoalCommon& common_of(const GoalConfig& config) {
  return std::visit([](const auto& c) -> const GoalCommon& { return c.common; }, config);
}

}  // namespace

SpecModel model_at(const TuningSpec& spec, int model, const Eigen::VectorXd& values) {
  SpecModel m = spec.models[model];
  m.model.parametric = m.model.parametric->with_values(values);
  m.model.system = m.model.parametric->nominal();
  return m;
}

SampledSpec::SampledSpec(const TuningSpec& spec, int model, const Eigen::VectorXd& values)
    : SampledSpec(spec, std::vector<SpecModel>{model_at(spec, model, values)}) {}

SampledSpec::SampledSpec(const TuningSpec& spec, std::vector<SpecModel> models) {
  static_cast<SpecFile&>(spec_) = static_cast<const SpecFile&>(spec);
  spec_.tuning = spec.tuning;
  spec_.goal_context = spec.goal_context;
  spec_.models = std::move(models);
  for (std::size_t g = 0; g < spec.goals.size(); ++g) {
    const GoalCommon& common = common_of(spec.goals[g]);
    hard_.push_back(common.hard);
    // A goal restricted to models keeps only those still here.
    GoalConfig config = spec.goals[g];
    if (!common.models.empty()) {
      std::vector<std::string> kept;
      for (const std::string& name : common.models) {
        for (const SpecModel& m : spec_.models) {
          if (m.name == name) kept.push_back(name);
        }
      }
      if (kept.empty()) continue;
      std::visit([&](auto& c) { c.common.models = kept; }, config);
    }
    spec_.goals.push_back(std::move(config));
    goal_map_.push_back(static_cast<int>(g));
  }
}

}  // namespace aerotune::uncertainty_detail
