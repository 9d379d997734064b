#include "aerotune/export/c_export.hpp"

#include <fmt/format.h>

#include "export/export_model.hpp"
#include "export/writers.hpp"

namespace aerotune {

CExport export_c(const Architecture& architecture, const ExportProvenance& provenance,
                 const CExportOptions& options) {
  // Every name is checked here, before any text exists.
  const export_detail::ExportModel model(architecture, options);

  CExport out;
  const GainsFile& g = provenance.gains;
  if (!g.spec_hash.empty() && !provenance.spec_hash.empty() && g.spec_hash != provenance.spec_hash) {
    out.warnings.push_back(fmt::format(
        "the spec ({}) differs from the one the gains were tuned with ({} {}); its parameters match",
        provenance.spec_hash, g.spec_path.empty() ? "hash" : g.spec_path, g.spec_hash));
  }
  std::vector<std::string> models;
  for (int m = 0; m < architecture.num_models(); ++m) models.push_back(architecture.model_name(m));
  if (!g.models.empty() && g.models != models) {
    std::string tuned, now;
    for (const auto& m : g.models) tuned += (tuned.empty() ? "" : ", ") + m;
    for (const auto& m : models) now += (now.empty() ? "" : ", ") + m;
    out.warnings.push_back(
        fmt::format("the gains were tuned for models [{}], the spec names [{}]", tuned, now));
  }
  out.gains_header = export_detail::gains_header(model, provenance, out.warnings);
  out.controller_header_file = model.controller_header_file();
  out.controller_header = export_detail::controller_header(model, provenance);
  out.controller_source_file = model.controller_source_file();
  out.controller_source = export_detail::controller_source(model, provenance);
  return out;
}

namespace export_detail {

std::string export_stamp(const ExportModel& model, const ExportProvenance& p) {
  std::string key = p.exported_utc + "\n" + p.spec_path + "\n" + p.spec_hash + "\n" + p.gains_path;
  for (const auto& h : p.model_hashes) key += "\n" + h;
  key += fmt::format("\n{}\n{}\n{}", model.options.prefix, c_type_name(model.options.precision),
                     model.options.header_file);
  for (int i = 0; i < model.arch.num_parameters(); ++i) {
    key += fmt::format("\n{}={}", model.arch.parameter_ref(i).name, model.arch.parameter(i).value);
  }
  const std::string hash = content_hash(key);  // "fnv1a64:<16 hex digits>"
  return "0x" + hash.substr(hash.find(':') + 1) + "ULL";
}

std::string stamp_check(const ExportModel& model, const ExportProvenance& provenance,
                        const std::string& file) {
  const std::string stamp = export_stamp(model, provenance);
  std::string out;
  const std::pair<std::string, std::string> checks[] = {
      {model.macro_prefix + "EXPORT_STAMP", model.options.header_file},
      {model.macro_prefix + "CONTROLLER_HEADER_STAMP", model.controller_header_file()}};
  for (const auto& [macro, other] : checks) {
    out += fmt::format(
        "#if !defined({0}) || {0} != {1}\n#error \"{2} and {3} come from different exports: "
        "export them again together\"\n#endif\n",
        macro, stamp, other, file);
  }
  return out + "\n";
}

}  // namespace export_detail

}  // namespace aerotune
