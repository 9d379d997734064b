#include "aerotune/ident/parametric_fit_model.hpp"

#include <memory>
#include <utility>

namespace aerotune {

FitModel parametric_fit_model(const ParametricStateSpace& model, std::vector<int> input_delays) {
  auto shared = std::make_shared<const ParametricStateSpace>(model);
  FitModel fit;
  for (const Channel& c : model.nominal().inputs()) fit.inputs.push_back(c.name);
  for (const Channel& c : model.nominal().outputs()) fit.outputs.push_back(c.name);
  for (const ModelParameter& p : model.parameters()) {
    FitParameter q;
    q.name = p.name;
    q.value = p.value;
    q.lower = p.lower;
    q.upper = p.upper;
    q.free = p.free;
    q.time_stage = p.stage == FitStage::kTime;
    fit.parameters.push_back(std::move(q));
  }
  fit.input_delays = std::move(input_delays);
  fit.matrices = [shared](const Eigen::VectorXd& values) {
    const StateSpace s = shared->evaluate(values);
    return ModelMatrices{s.a(), s.b(), s.c(), s.d()};
  };
  fit.derivative = [shared](const Eigen::VectorXd& values, int k) {
    // A parameter in no entry (a delay) has zero derivatives: 0 x 0 stands for them.
    if (shared->entries_of(k).empty()) return ModelMatrices{};
    StateSpaceDerivative d = shared->derivative(values, k);
    return ModelMatrices{std::move(d.da), std::move(d.db), std::move(d.dc), std::move(d.dd)};
  };
  return fit;
}

}  // namespace aerotune
