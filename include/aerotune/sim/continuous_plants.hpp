// The architecture the hybrid simulation should fly: the same diagram and
// parameter values, with each model's plant given as its continuous-time
// model, so simulate_hybrid() integrates it between samples (CVODE) and the
// intersample motion is real, instead of stepping the discretised plant the
// tuner works with (exact at the samples only).
#pragma once

#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune {

// `models[m]` replaces model m's plant (same model names); a discrete model
// must have the architecture's sample time and is stepped as is. Throws
// InputError for a wrong model count or a model whose channels do not
// include the diagram's plant inputs and outputs.
Architecture with_continuous_plants(const Architecture& architecture,
                                    const std::vector<StateSpace>& models);

}  // namespace aerotune
