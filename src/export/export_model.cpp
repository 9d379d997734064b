#include "export/export_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "aerotune/core/error.hpp"

namespace aerotune::export_detail {

std::string c_identifier(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) c = '_';
  }
  return out;
}

std::string to_upper(const std::string& text) {
  std::string out = text;
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

std::string to_lower(const std::string& text) {
  std::string out = text;
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string comment_text(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      out += ' ';
    } else if (c == '*' && i + 1 < text.size() && text[i + 1] == '/') {
      out += "* ";
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      out += "/ ";
    } else {
      out += c;
    }
  }
  return out;
}

namespace {

// A prefix must be a C identifier that no reserved name starts with.
void check_prefix(const std::string& prefix) {
  bool ok = !prefix.empty() && (std::isalpha(static_cast<unsigned char>(prefix[0])) != 0);
  for (char c : prefix) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  // "__" anywhere is reserved in C++, and the prefix is followed by '_'.
  ok = ok && prefix.back() != '_' && prefix.find("__") == std::string::npos;
  if (!ok) {
    throw InputError(fmt::format(
        "--prefix '{}': must be a C identifier starting with a letter (letters, digits, single "
        "'_' inside), e.g. 'aerotune' or 'r50_inner'",
        prefix));
  }
}

void check_header_file(const std::string& name) {
  bool ok = !name.empty() && name.find('/') == std::string::npos;
  for (char c : name) ok = ok && c != '"' && c != '\\' && c != '\n' && c != '>' && c != '<';
  if (!ok) {
    throw InputError(fmt::format(
        "header file name '{}': must be a plain file name (no directory, quotes or backslashes) "
        "for the controller source's #include",
        name));
  }
}

}  // namespace

ExportModel::ExportModel(const Architecture& architecture, const CExportOptions& opts)
    : arch(architecture), controller(architecture), options(opts) {
  check_prefix(options.prefix);
  check_header_file(options.header_file);
  macro_prefix = to_upper(options.prefix) + "_";
  name_prefix = to_lower(options.prefix) + "_";
  if (options.header_file == controller_header_file() || options.header_file == controller_source_file()) {
    throw InputError(fmt::format(
        "header file name '{}' is also the name of the generated controller source; the #include "
        "would be ambiguous: name the gains header e.g. '{}gains.h'",
        options.header_file, name_prefix));
  }

  // Fixed names of the generated files.
  for (const char* fixed :
       {"GAINS_H_", "CONTROLLER_H_", "GAINS_PRECISION_DOUBLE", "GAINS_PRECISION_FLOAT",
        "SAMPLE_TIME_S", "SAMPLE_RATE_HZ", "NAME", "NUM_COMMANDS", "NUM_MEASUREMENTS",
        "NUM_ACTUATORS", "NUM_STATES", "NUM_SIGNALS"}) {
    claim(macro_prefix + fixed, "a fixed name of the export");
  }
  for (const char* fixed : {"real", "controller_state", "controller_init", "controller_reset",
                            "controller_step", "clamp"}) {
    claim(name_prefix + fixed, "a fixed name of the export");
  }

  for (int i = 0; i < arch.num_parameters(); ++i) {
    const std::string& name = arch.parameter_ref(i).name;
    parameter_macros.push_back(macro_prefix + to_upper(c_identifier(name)));
    claim(parameter_macros.back(), fmt::format("parameter '{}'", name));
  }

  const Diagram& d = arch.diagram();
  int offset = 0;
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const Block& blk = *d.blocks[b].block;
    BlockNames names;
    const std::string base = c_identifier(blk.name());
    names.macro = macro_prefix + to_upper(base);
    names.id = name_prefix + to_lower(base);
    names.state_offset = offset;
    offset += blk.num_states();
    const std::string what = fmt::format("block '{}'", blk.name());
    claim(names.id + "_a", what);  // the .c's static arrays
    claim(names.id + "_b", what);
    claim(names.id + "_c", what);
    claim(names.id + "_d", what);
    for (const char* m : {"_SS_A", "_SS_B", "_SS_C", "_SS_D"}) claim(names.macro + m, what);
    if (blk.num_states() > 0) {
      claim(macro_prefix + "STATE_" + to_upper(base), what);
    }
    const StateSpace& r = blk.realization();
    names.difference_equations = r.num_states() > 0 && r.num_inputs() == 1;
    if (names.difference_equations) {
      claim(names.macro + "_ORDER", what);
      names.denominator_macro = names.macro + "_A";
      for (int k = 1; k <= r.num_states(); ++k) claim(fmt::format("{}{}", names.denominator_macro, k), what);
      for (int o = 0; o < r.num_outputs(); ++o) {
        names.numerator_macros.push_back(
            r.num_outputs() == 1 ? names.macro + "_B"
                                 : names.macro + "_" + to_upper(c_identifier(blk.outputs()[o].name)) + "_B");
        for (int k = 0; k <= r.num_states(); ++k) {
          claim(fmt::format("{}{}", names.numerator_macros.back(), k), what);
        }
      }
    }
    blocks.push_back(std::move(names));
  }
  num_states = offset;

  for (int s = 0; s < arch.num_signals(); ++s) {
    signal_macros.push_back(macro_prefix + "SIGNAL_" + to_upper(c_identifier(arch.signal_name(s))));
    claim(signal_macros.back(), fmt::format("signal '{}'", arch.signal_name(s)));
  }
  for (int s : controller.exogenous_signals()) {
    command_macros.push_back(macro_prefix + "COMMAND_" + to_upper(c_identifier(arch.signal_name(s))));
    claim(command_macros.back(), fmt::format("input '{}'", arch.signal_name(s)));
  }
  for (int s : controller.measurement_signals()) {
    measurement_macros.push_back(macro_prefix + "MEASUREMENT_" +
                                 to_upper(c_identifier(arch.signal_name(s))));
    claim(measurement_macros.back(), fmt::format("measurement '{}'", arch.signal_name(s)));
  }
  for (int s : controller.actuator_signals()) {
    actuator_macros.push_back(macro_prefix + "ACTUATOR_" + to_upper(c_identifier(arch.signal_name(s))));
    claim(actuator_macros.back(), fmt::format("actuator '{}'", arch.signal_name(s)));
  }

  // Task-named aliases: the limits of each saturation that drives a plant
  // input, named by that input, and each PID/PI block's anti-windup gain.
  const auto& plant_inputs = arch.plant_input_signals();
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const Block& blk = *d.blocks[b].block;
    const auto& data = controller.blocks()[b];
    if (data.saturation && !data.out.empty() && data.out[0] >= 0 &&
        std::find(plant_inputs.begin(), plant_inputs.end(), data.out[0]) != plant_inputs.end()) {
      const std::string act = arch.signal_name(data.out[0]);
      const std::string base = macro_prefix + to_upper(c_identifier(act));
      const int lo = block_parameter(static_cast<int>(b), "lower");
      const int hi = block_parameter(static_cast<int>(b), "upper");
      if (lo >= 0) actuator_limits.push_back({base + "_MIN", lo, "lower limit of " + act});
      if (hi >= 0) actuator_limits.push_back({base + "_MAX", hi, "upper limit of " + act});
    }
    if (blk.type() == "pid" || blk.type() == "pi") {
      const int kaw = block_parameter(static_cast<int>(b), "kaw");
      if (kaw >= 0) {
        antiwindup_gains.push_back({blocks[b].macro + "_ANTIWINDUP_GAIN", kaw,
                                    "back-calculation gain of " + blk.name() +
                                        " (integrator += Ts kaw (u_sat - u)) [1/s]"});
      }
    }
  }
  for (const auto& a : actuator_limits) claim(a.macro, "actuator limit " + a.comment);
  for (const auto& a : antiwindup_gains) claim(a.macro, "anti-windup gain " + a.comment);
}

std::string ExportModel::literal(double value, const std::string& what) const {
  return c_literal(value, options.precision, what);
}

int ExportModel::block_parameter(int block, const std::string& name) const {
  for (int i = 0; i < arch.num_parameters(); ++i) {
    if (arch.parameter_ref(i).block == block && arch.parameter(i).name == name) return i;
  }
  return -1;
}

void ExportModel::claim(const std::string& name, const std::string& what) {
  const auto [it, inserted] = claimed_.emplace(name, what);
  if (!inserted && it->second != what) {
    throw InputError(fmt::format(
        "export: {} and {} would both be named '{}' in C; rename one of them in the spec",
        it->second, what, name));
  }
}

}  // namespace aerotune::export_detail
