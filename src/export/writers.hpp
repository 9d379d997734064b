// The two text generators of the C export (one file each).
#pragma once

#include <string>
#include <vector>

#include "aerotune/export/c_export.hpp"
#include "export/export_model.hpp"

namespace aerotune::export_detail {

// src/export/gains_header.cpp
std::string gains_header(const ExportModel& model, const ExportProvenance& provenance,
                         const std::vector<std::string>& warnings);

// src/export/controller_source.cpp
std::string controller_header(const ExportModel& model, const ExportProvenance& provenance);
std::string controller_source(const ExportModel& model, const ExportProvenance& provenance);

// One export's stamp, written into all three files: a hash of everything the
// export was made from (its provenance, every parameter's value, the
// options), as a C integer literal. The controller refuses at compile time a
// gains header or controller header of another export, so that a set left
// half replaced (an interrupted write) cannot be built.
std::string export_stamp(const ExportModel& model, const ExportProvenance& provenance);

// The compile-time check of the stamp, for the controller header and source.
std::string stamp_check(const ExportModel& model, const ExportProvenance& provenance,
                        const std::string& file);

// The banner's first lines, shared by all three files.
std::string banner_start(const std::string& file, const std::string& what,
                         const ExportProvenance& provenance);

}  // namespace aerotune::export_detail
