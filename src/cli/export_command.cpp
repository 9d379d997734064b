// aerotune export GAINS --spec SPEC --c-header FILE [--prefix NAME]
//   [--float|--double] [--c-source DIR]: the tuned controller as C for a
// flight computer (src/export). Every file is generated and checked before
// the first is written, so bad input writes nothing.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "aerotune/core/error.hpp"
#include "aerotune/export/c_export.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/io/text_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "cli/commands.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

namespace {

struct ExportArgs {
  std::string gains;
  std::string spec;
  std::string c_header;
  std::string c_source_dir;
  std::string prefix = "aerotune";
  bool single = false;
  bool dual = false;
};

// The export's date: SOURCE_DATE_EPOCH when set (reproducible builds: the
// same inputs then give the same bytes), else now; ISO 8601 UTC.
std::string export_date() {
  std::time_t t = std::time(nullptr);
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH"); epoch && *epoch) {
    char* end = nullptr;
    const long long v = std::strtoll(epoch, &end, 10);
    if (*end != '\0' || v < 0) {
      throw InputError(fmt::format("SOURCE_DATE_EPOCH='{}' is not a non-negative integer", epoch));
    }
    t = static_cast<std::time_t>(v);
  }
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

// Creates the directory a file goes into (after every check has passed).
void make_directory(const std::filesystem::path& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create directory ({})", dir.string(), ec.message()));
}

void run_export(const ExportArgs& a) {
  namespace fs = std::filesystem;
  const TuningSpec spec = load_tuning_spec(a.spec);
  Architecture arch = build_architecture(spec);
  ExportProvenance provenance;
  provenance.gains = load_gains_file(a.gains);
  apply_gains(provenance.gains, a.gains, arch);  // all or nothing; names the file and parameter
  provenance.exported_utc = export_date();
  provenance.spec_path = spec.path;
  provenance.spec_hash = spec.hash;
  provenance.gains_path = a.gains;
  for (const SpecModel& m : spec.models) {
    std::string hash = content_hash(read_text_file(m.path, "model file"));
    // A sample file holds only parameter values: the model it samples is
    // half of what was tuned on.
    if (!m.model.sample_of.empty()) {
      hash += fmt::format(", sample of {} {}", std::filesystem::path(m.model.sample_of).filename().string(),
                          content_hash(read_text_file(m.model.sample_of, "model file")));
    }
    provenance.model_hashes.push_back(hash);
  }

  CExportOptions options;
  options.prefix = a.prefix;
  options.precision = a.single ? CPrecision::kFloat : CPrecision::kDouble;
  const bool to_stdout = a.c_header == "-";
  if (!to_stdout) {
    const fs::path header(a.c_header);
    if (!header.has_filename()) {
      throw InputError(fmt::format("--c-header '{}': names a directory, not a file", a.c_header));
    }
    options.header_file = header.filename().string();
  } else {
    options.header_file = a.prefix + "_gains.h";
  }
  const CExport out = export_c(arch, provenance, options);

  if (!a.c_source_dir.empty() && fs::exists(a.c_source_dir) && !fs::is_directory(a.c_source_dir)) {
    throw InputError(fmt::format("--c-source '{}': exists and is not a directory", a.c_source_dir));
  }
  // Everything is generated; now write.
  // The three files as one set: all written to temporaries, then renamed
  // together (and each checks at compile time that the others are of its
  // export).
  if (!to_stdout) make_directory(fs::path(a.c_header).parent_path());
  std::vector<std::pair<std::string, std::string>> files = {{a.c_header, out.gains_header}};
  if (!a.c_source_dir.empty()) {
    make_directory(a.c_source_dir);
    files.emplace_back((fs::path(a.c_source_dir) / out.controller_header_file).string(),
                       out.controller_header);
    files.emplace_back((fs::path(a.c_source_dir) / out.controller_source_file).string(),
                       out.controller_source);
  }
  write_files_atomically(files);
  for (const auto& w : out.warnings) fmt::print(stderr, "aerotune: warning: {}\n", w);
  if (!to_stdout) {
    fmt::print("wrote {} ({}, {} parameters)\n", a.c_header, c_type_name(options.precision),
               arch.num_parameters());
    if (!a.c_source_dir.empty()) {
      fmt::print("wrote {} and {} (reference controller, C99)\n",
                 (fs::path(a.c_source_dir) / out.controller_header_file).string(),
                 (fs::path(a.c_source_dir) / out.controller_source_file).string());
    }
  }
}

}  // namespace

void register_export_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export", "Export tuned gains as a C header and, optionally, a C99 reference controller");
  auto a = std::make_shared<ExportArgs>();
  cmd->add_option("GAINS", a->gains, "Gains file (from tune or sweep)")->required();
  cmd->add_option("--spec", a->spec, "The tuning spec the gains belong to")->required();
  cmd->add_option("--c-header", a->c_header, "Write the gains header here (- for stdout)")->required();
  cmd->add_option("--prefix", a->prefix,
                  "C name prefix: functions <prefix>_..., macros <PREFIX>_... (default aerotune)");
  auto* single = cmd->add_flag("--float", a->single, "Single-precision values and controller");
  auto* dual = cmd->add_flag("--double", a->dual, "Double precision (the default)");
  single->excludes(dual);
  cmd->add_option("--c-source", a->c_source_dir,
                  "Also write <prefix>_controller.h/.c, the whole discrete controller in C99, here");
  cmd->callback([a] { run_export(*a); });
}

}  // namespace aerotune::cli
