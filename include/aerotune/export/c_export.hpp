// Firmware export: the tuned controller as C a flight computer can build.
//
// - The gains header: sample time, every parameter by axis, actuator limits
//   and anti-windup gains, each filter's difference equation, and every
//   block's discrete realisation, as macros under one prefix; C99 and C++.
// - The reference controller (<prefix>_controller.h/.c): a dependency-free
//   C99 implementation of the whole discrete controller. It is generated
//   from the engine's own DiscreteController (src/sim): the same
//   realisations (taken from the header's macros), the same evaluation
//   order (every output of the sample in Architecture::time_order(), the
//   saturation as out = clamp(in), excess = out - in, then every block's
//   state update x = A x + B u), the same summation order, so in double
//   precision it reproduces DiscreteController::step to round-off.
//
// The library returns text; writing files is the caller's (src/cli's) job.
#pragma once

#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/export/c_literal.hpp"
#include "aerotune/io/gains_file.hpp"

namespace aerotune {

struct CExportOptions {
  // C identifier naming everything exported: functions and types are
  // <prefix>_..., macros <PREFIX>_... (upper case). Two controllers exported
  // with different prefixes link into one firmware.
  std::string prefix = "aerotune";
  CPrecision precision = CPrecision::kDouble;
  // File name under which the controller source #includes the gains header
  // (the basename of --c-header); the build puts both on the include path.
  std::string header_file = "aerotune_gains.h";
};

// Where the export came from, for the banner.
struct ExportProvenance {
  std::string exported_utc;  // when the export ran (ISO 8601); "" leaves it out
  std::string spec_path;     // the spec the architecture was built from
  std::string spec_hash;     // content_hash() of its bytes
  std::string gains_path;    // the gains file exported
  // content_hash() of each model file, in architecture model order; empty
  // leaves them out.
  std::vector<std::string> model_hashes;
  GainsFile gains;           // its contents: the tune's provenance and goal values
};

struct CExport {
  std::string gains_header;            // text of the gains header
  std::string controller_header_file;  // "<prefix>_controller.h"
  std::string controller_header;
  std::string controller_source_file;  // "<prefix>_controller.c"
  std::string controller_source;
  // Things the user should know that do not stop the export (the spec's
  // hash differs from the one the gains were tuned with, ...). Also in the
  // banner.
  std::vector<std::string> warnings;
};

// Exports `architecture` at its current parameter values (apply_gains first).
// Throws InputError, before producing anything, for a prefix or header name
// that is not usable in C, two names that would map to the same C
// identifier, a value C cannot spell (non-finite, beyond float), or a plant
// whose outputs feed through from its inputs (the controller could not be
// stepped ahead of the plant).
CExport export_c(const Architecture& architecture, const ExportProvenance& provenance,
                 const CExportOptions& options = {});

}  // namespace aerotune
