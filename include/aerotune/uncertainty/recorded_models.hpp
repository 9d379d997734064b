// The models a worst-case tune added to its set, read back from the gains
// file that records them (GainsFile::worst_case_models), so that every
// command analyses, reports and simulates a worst-case design on the set it
// was tuned on, not on the spec's nominal models alone.
#pragma once

#include <string>

#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"

namespace aerotune {

// The spec on its own models and, after them in the gains file's order,
// each recorded model: the spec model `of` (a worst-case model of the
// spec) with the recorded uncertain parameters at their values, the others
// at the model's own. A gains file without such records gives the spec
// unchanged. InputError (at the record's location, or
// "source: worst_case_models[i]", with the nearest valid name) for a record whose `of` is not a worst-case model of
// the spec, whose name is already a model's, or whose value names no
// uncertain parameter of that model or lies outside its box.
TuningSpec with_recorded_models(const TuningSpec& spec, const GainsFile& gains,
                                const std::string& source);

}  // namespace aerotune
