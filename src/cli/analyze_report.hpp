// The analyze report (text and JSON), shared by `analyze` and `tune`.
#pragma once

#include <string>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "cli/format.hpp"

namespace aerotune::cli {

// The JSON contract of `aerotune analyze --json` ; `tune --json` adds to it.
Json analysis_json(const TuningSpec& spec, const Architecture& arch, const ArchitectureAnalysis& a);
std::string analysis_text(const TuningSpec& spec, const Architecture& arch, const ArchitectureAnalysis& a);

}  // namespace aerotune::cli
