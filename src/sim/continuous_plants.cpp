#include "aerotune/sim/continuous_plants.hpp"

#include <fmt/format.h>

#include <memory>
#include <string>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {

Architecture with_continuous_plants(const Architecture& arch,
                                    const std::vector<StateSpace>& models) {
  if (static_cast<int>(models.size()) != arch.num_models()) {
    throw InputError(fmt::format("continuous plants: {} models given, the architecture has {}",
                                 models.size(), arch.num_models()));
  }
  std::vector<std::unique_ptr<Block>> plants;
  std::vector<std::string> names;
  for (int m = 0; m < arch.num_models(); ++m) {
    BlockSpec spec;
    spec.type = "plant";
    spec.name = arch.plant(m).name();
    spec.sample_time = arch.sample_time();
    spec.model = models[m];
    plants.push_back(make_block(spec));
    names.push_back(arch.model_name(m));
  }
  Architecture out(arch.diagram(), std::move(plants), std::move(names));
  out.set_parameter_values(arch.parameter_values());
  return out;
}

}  // namespace aerotune
