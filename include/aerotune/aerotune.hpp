// The engine's public API in one include: a spec read and assembled into a
// tuning problem, the tuner, analysis, simulation, export and sweep.
#pragma once

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/export/c_export.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/io/model_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/sim/manoeuvre_simulation.hpp"
#include "aerotune/sweep/sweep.hpp"
#include "aerotune/tune/tune.hpp"
#include "aerotune/uncertainty/monte_carlo.hpp"
#include "aerotune/uncertainty/worst_case.hpp"
