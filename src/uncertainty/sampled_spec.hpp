// A spec narrowed to given models: its own models replaced by `models`
// (each a spec model at other parameter values), keeping the goals that
// apply to them. Goals name models by name, so a sample keeps the name of
// the model it samples and a goal restricted to that model applies to it.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "aerotune/problem/tuning_spec.hpp"

namespace aerotune::uncertainty_detail {

// `spec.models[model]` at parameter `values` (every parameter of its
// parametric model), under the same name.
SpecModel model_at(const TuningSpec& spec, int model, const Eigen::VectorXd& values);

class SampledSpec {
 public:
  // The spec on spec.models[model] at `values` alone.
  SampledSpec(const TuningSpec& spec, int model, const Eigen::VectorXd& values);
  // The spec on `models` (names unique).
  SampledSpec(const TuningSpec& spec, std::vector<SpecModel> models);

  const TuningSpec& spec() const { return spec_; }
  // Index into the original spec's goals of this spec's goal `goal`.
  int spec_goal(int goal) const { return goal_map_[goal]; }
  bool is_hard(int spec_goal) const { return hard_[spec_goal]; }

 private:
  TuningSpec spec_;
  std::vector<int> goal_map_;
  std::vector<bool> hard_;
};

}  // namespace aerotune::uncertainty_detail
