#include "aerotune/blocks/plant.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/discretize.hpp"

namespace aerotune {

namespace {

StateSpace discrete_model(const std::string& block, double ts, const StateSpace& model) {
  if (!model.is_discrete()) return discretize(model, ts);
  // The same sample time up to rounding of how it was written (e.g. 1/100).
  if (std::abs(model.sample_time() - ts) > 1e-12 * ts) {
    throw InputError(fmt::format(
        "block '{}' (plant): the model is discrete with Ts = {} s, but the controller runs at "
        "Ts = {} s; give a continuous model or one sampled at the controller rate",
        block, model.sample_time(), ts));
  }
  return StateSpace(model.a(), model.b(), model.c(), model.d(), ts, model.states(),
                    model.inputs(), model.outputs());
}

}  // namespace

PlantBlock::PlantBlock(std::string name, double sample_time, const StateSpace& model)
    : Block(name, sample_time, model.inputs(), model.outputs(), {}),
      model_(model),
      discrete_(discrete_model(name, sample_time, model)) {
  rebuild();
}

StateSpace PlantBlock::build(std::vector<RealizationDerivative>& /*derivatives*/) const {
  return discrete_;
}

}  // namespace aerotune
