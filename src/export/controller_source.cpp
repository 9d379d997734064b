// The reference controller in C99: straight-line code generated from the
// engine's DiscreteController, statement for statement:
//   1. the sample's commands and measurements into the signal vector;
//   2. every controller output port in DiscreteController::order()
//      (Architecture::time_order without the plant): a saturation as
//      out = clamp(in, lower, upper), excess = out - in; any other block as
//      y = C x + D u, summed in the order step() sums (states, then inputs);
//   3. every block's state update x = (A x) + (B u), in diagram order;
//   4. the plant inputs out.
// Coefficients that are exactly zero are left out (adding a zero product
// changes no finite sum); the +-1 of parameterless blocks (sums) are
// written as additions and subtractions. Everything else reads the static
// const arrays initialised from the gains header's _SS_ macros, so the
// numbers live in one place.
#include <fmt/format.h>

#include <set>
#include <sstream>

#include "export/writers.hpp"

namespace aerotune::export_detail {

namespace {


// Builds one sum of coefficient * value terms, left to right.
class Sum {
 public:
  // `literal_unit` writes a +-1 coefficient as a sign instead.
  // `coefficient_ref` gives the C expression of the coefficient (an array
  // element), asked for only when the term is written with it.
  template <typename Ref>
  void add(double coefficient, const Ref& coefficient_ref, const std::string& value,
           bool literal_unit) {
    if (coefficient == 0.0) return;
    const bool unit = literal_unit && (coefficient == 1.0 || coefficient == -1.0);
    if (unit) {
      if (text_.empty()) {
        text_ = coefficient > 0 ? value : "-" + value;
      } else {
        text_ += (coefficient > 0 ? " + " : " - ") + value;
      }
    } else {
      text_ += (text_.empty() ? "" : " + ") + coefficient_ref() + " * " + value;
    }
    ++terms_;
  }
  bool empty() const { return terms_ == 0; }
  int terms() const { return terms_; }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
  int terms_ = 0;
};

struct Generator {
  const ExportModel& model;
  std::set<std::string> used_arrays;  // which static arrays the code reads

  std::string array_ref(int block, char matrix, Eigen::Index row, Eigen::Index col,
                        Eigen::Index cols) {
    const std::string name = model.blocks[block].id + "_" + matrix;
    used_arrays.insert(name);
    return fmt::format("{}[{}]", name, row * cols + col);
  }

  std::string signal_comment(int s) const { return model.arch.signal_name(s); }
};

}  // namespace

std::string controller_header(const ExportModel& model, const ExportProvenance& p) {
  const Architecture& arch = model.arch;
  const DiscreteController& ctrl = model.controller;
  const std::string& M = model.macro_prefix;
  const std::string& n = model.name_prefix;
  const std::string real = n + "real";
  const std::string state = n + "controller_state";
  std::ostringstream os;
  os << banner_start(model.controller_header_file(), "reference controller, C99 and C++ interface", p);
  os << " * Gains:       " << comment_text(model.options.header_file) << " (provenance and every number)\n";
  os << " *\n";
  os << " * Usage: init once, then step once per sample (every " << fmt::format("{:.6g}", arch.sample_time())
     << " s) with the\n";
  os << " * commands and measurements of that sample; reset returns to rest. No dynamic\n";
  os << " * memory, no globals: the caller owns the state, one per controller instance.\n";
  os << " */\n";
  const std::string guard = M + "CONTROLLER_H_";
  os << "#ifndef " << guard << "\n#define " << guard << "\n\n";
  os << "/* This export's stamp (see " << model.controller_source_file() << "). */\n";
  os << "#define " << M << "CONTROLLER_HEADER_STAMP " << export_stamp(model, p) << "\n\n";
  os << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n";
  os << "/* Every public name of this controller is " << n << "<id>; " << M
     << "NAME(id) spells it, so\n * code written against one export builds against another "
        "prefix by changing one macro. */\n";
  os << "#define " << M << "NAME(id) " << n << "##id\n\n";
  os << "typedef " << c_type_name(model.options.precision) << " " << real << ";\n\n";

  // `units[i]`: the plant channel's unit ("" when unknown), so firmware
  // converts its own sensor units (m/s vs ft/s) to the models'.
  const auto defines = [&](const std::vector<std::string>& names, const std::vector<int>& signals,
                           const std::vector<std::string>& units) {
    std::size_t width = 0;
    for (const auto& s : names) width = std::max(width, s.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
      os << "#define " << names[i] << std::string(width - names[i].size() + 1, ' ') << i;
      std::string comment = arch.signal_name(signals[i]);
      if (i < units.size() && !units[i].empty()) comment += " [" + units[i] + "]";
      os << "  /* " << comment_text(comment) << " */\n";
    }
  };
  std::vector<std::string> measurement_units, actuator_units;
  if (arch.num_models() > 0) {
    const StateSpace& plant = arch.plant(0).realization();
    for (int ch : arch.plant_output_channels(0)) measurement_units.push_back(plant.outputs()[ch].unit);
    for (int ch : arch.plant_input_channels(0)) actuator_units.push_back(plant.inputs()[ch].unit);
  }
  os << "#define " << M << "NUM_COMMANDS " << ctrl.num_exogenous()
     << "      /* commands[]: the exogenous inputs */\n";
  os << "#define " << M << "NUM_MEASUREMENTS " << ctrl.num_measurements()
     << "  /* measurements[]: the plant outputs read */\n";
  os << "#define " << M << "NUM_ACTUATORS " << ctrl.num_actuators()
     << "     /* actuators[]: the plant inputs, saturated */\n";
  os << "#define " << M << "NUM_STATES " << model.num_states << "\n";
  os << "#define " << M << "NUM_SIGNALS " << arch.num_signals() << "\n\n";
  os << "/* Index of each entry of commands[]. */\n";
  defines(model.command_macros, ctrl.exogenous_signals(), {});
  os << "\n/* Index of each entry of measurements[], in the models' units. */\n";
  defines(model.measurement_macros, ctrl.measurement_signals(), measurement_units);
  os << "\n/* Index of each entry of actuators[] (plant-input units, within the actuator limits). */\n";
  defines(model.actuator_macros, ctrl.actuator_signals(), actuator_units);
  os << "\n/* First entry of each block's states in state->x (e.g. to start a command filter\n"
        " * at the current attitude). */\n";
  {
    std::vector<std::string> names;
    std::vector<int> offsets;
    std::size_t width = 0;
    const Diagram& d = arch.diagram();
    for (std::size_t b = 0; b < d.blocks.size(); ++b) {
      if (d.blocks[b].block->num_states() == 0) continue;
      names.push_back(M + "STATE_" + to_upper(c_identifier(d.blocks[b].block->name())));
      offsets.push_back(model.blocks[b].state_offset);
      width = std::max(width, names.back().size());
    }
    for (std::size_t i = 0; i < names.size(); ++i) {
      os << "#define " << names[i] << std::string(width - names[i].size() + 1, ' ') << offsets[i] << "\n";
    }
  }
  os << "\n/* Index of each signal in state->signal (its value at the last step, for logging). */\n";
  {
    std::vector<int> all;
    for (int s = 0; s < arch.num_signals(); ++s) all.push_back(s);
    std::size_t width = 0;
    for (const auto& s : model.signal_macros) width = std::max(width, s.size());
    for (int s = 0; s < arch.num_signals(); ++s) {
      os << "#define " << model.signal_macros[s] << std::string(width - model.signal_macros[s].size() + 1, ' ')
         << s << "\n";
    }
  }
  os << "\ntypedef struct " << state << " {\n";
  os << "  " << real << " x[" << std::max(1, model.num_states) << "];       /* block states, diagram order"
     << (model.num_states == 0 ? " (none; one unused entry)" : "") << " */\n";
  os << "  " << real << " signal[" << std::max(1, arch.num_signals())
     << "];  /* every signal at the last step */\n";
  os << "} " << state << ";\n\n";
  os << "/* Sets every field of a fresh state (call once before the first step). */\n";
  os << "void " << n << "controller_init(" << state << "* state);\n";
  os << "/* Back to rest: every block state and signal zero (e.g. when disarmed). */\n";
  os << "void " << n << "controller_reset(" << state << "* state);\n";
  os << "/* One sample: commands[" << M << "NUM_COMMANDS] and measurements[" << M
     << "NUM_MEASUREMENTS]\n * in, actuators[" << M
     << "NUM_ACTUATORS] out (saturated, anti-windup applied), the state advanced. */\n";
  os << "void " << n << "controller_step(" << state << "* state, const " << real << "* commands,\n";
  os << "    const " << real << "* measurements, " << real << "* actuators);\n\n";
  os << "#ifdef __cplusplus\n}  /* extern \"C\" */\n#endif\n\n";
  os << "#endif /* " << guard << " */\n";
  return os.str();
}

std::string controller_source(const ExportModel& model, const ExportProvenance& p) {
  const Architecture& arch = model.arch;
  const Diagram& d = arch.diagram();
  const DiscreteController& ctrl = model.controller;
  const std::string& M = model.macro_prefix;
  const std::string& n = model.name_prefix;
  const std::string real = n + "real";
  const std::string state = n + "controller_state";
  Generator gen{model, {}};

  // The step function's body first, so the arrays it reads are known.
  std::ostringstream body;
  bool any_saturation = false;
  body << "  /* The sample's inputs. */\n";
  for (std::size_t k = 0; k < ctrl.exogenous_signals().size(); ++k) {
    body << fmt::format("  s[{}] = commands[{}];  /* {} */\n", ctrl.exogenous_signals()[k], k,
                        comment_text(gen.signal_comment(ctrl.exogenous_signals()[k])));
  }
  for (std::size_t k = 0; k < ctrl.measurement_signals().size(); ++k) {
    body << fmt::format("  s[{}] = measurements[{}];  /* {} */\n", ctrl.measurement_signals()[k], k,
                        comment_text(gen.signal_comment(ctrl.measurement_signals()[k])));
  }
  body << "\n  /* Outputs of the sample, in feedthrough order. */\n";
  for (const auto& port : ctrl.order()) {
    const auto& b = ctrl.blocks()[port.block];
    const Block& blk = *d.blocks[port.block].block;
    const int s = b.out[port.port];
    if (s < 0) continue;
    const std::string where = comment_text(fmt::format("{} = {}.{}", arch.signal_name(s), blk.name(),
                                                       blk.outputs()[port.port].name));
    if (b.saturation) {
      any_saturation = true;
      const int lo = model.block_parameter(port.block, "lower");
      const int hi = model.block_parameter(port.block, "upper");
      // The limits as the engine holds them; by parameter macro when they are that parameter.
      const std::string lo_text = lo >= 0 && arch.parameter(lo).value == b.lower
                                      ? model.parameter_macros[lo]
                                      : model.literal(b.lower, blk.name() + " lower");
      const std::string hi_text = hi >= 0 && arch.parameter(hi).value == b.upper
                                      ? model.parameter_macros[hi]
                                      : model.literal(b.upper, blk.name() + " upper");
      const std::string clamp = fmt::format("{}clamp(s[{}], {}, {})", n, b.in[0], lo_text, hi_text);
      if (port.port == 0) {
        body << fmt::format("  s[{}] = {};  /* {} */\n", s, clamp, where);
      } else {
        body << fmt::format("  s[{}] = {} - s[{}];  /* {} */\n", s, clamp, b.in[0], where);
      }
      continue;
    }
    const bool literal_unit = blk.num_parameters() == 0;
    Sum sum;
    for (Eigen::Index t = 0; t < b.x.size(); ++t) {
      sum.add(b.c(port.port, t), [&] { return gen.array_ref(port.block, 'c', port.port, t, b.c.cols()); },
              fmt::format("x[{}]", model.blocks[port.block].state_offset + t), literal_unit);
    }
    for (std::size_t i = 0; i < b.in.size(); ++i) {
      sum.add(b.d(port.port, static_cast<Eigen::Index>(i)),
              [&] { return gen.array_ref(port.block, 'd', port.port, static_cast<Eigen::Index>(i), b.d.cols()); },
              fmt::format("s[{}]", b.in[i]), literal_unit);
    }
    body << fmt::format("  s[{}] = {};  /* {} */\n", s, sum.empty() ? std::string("0") : sum.text(),
                        where);
  }
  body << "\n  /* State updates, x = (A x) + (B u), once every signal of the sample is known. */\n";
  for (std::size_t bi = 0; bi < ctrl.blocks().size(); ++bi) {
    const auto& b = ctrl.blocks()[bi];
    if (b.x.size() == 0) continue;
    const Block& blk = *d.blocks[bi].block;
    const int off = model.blocks[bi].state_offset;
    const bool literal_unit = blk.num_parameters() == 0;
    body << "  { /* " << comment_text(blk.name() + " (" + blk.type() + ")") << " */\n";
    for (Eigen::Index i = 0; i < b.x.size(); ++i) {
      Sum ax, bu;
      for (Eigen::Index j = 0; j < b.x.size(); ++j) {
        ax.add(b.a(i, j), [&] { return gen.array_ref(static_cast<int>(bi), 'a', i, j, b.a.cols()); },
               fmt::format("x[{}]", off + j), literal_unit);
      }
      for (std::size_t k = 0; k < b.in.size(); ++k) {
        bu.add(b.b(i, static_cast<Eigen::Index>(k)),
               [&] { return gen.array_ref(static_cast<int>(bi), 'b', i, static_cast<Eigen::Index>(k), b.b.cols()); },
               fmt::format("s[{}]", b.in[k]), literal_unit);
      }
      std::string expr;
      if (!ax.empty() && !bu.empty()) {
        expr = "(" + ax.text() + ") + (" + bu.text() + ")";
      } else if (!ax.empty()) {
        expr = ax.text();
      } else if (!bu.empty()) {
        expr = bu.text();
      } else {
        expr = "0";
      }
      body << fmt::format("    const {} n{} = {};\n", real, i, expr);
    }
    for (Eigen::Index i = 0; i < b.x.size(); ++i) body << fmt::format("    x[{}] = n{};\n", off + i, i);
    body << "  }\n";
  }
  body << "\n  /* The plant inputs. */\n";
  for (std::size_t k = 0; k < ctrl.actuator_signals().size(); ++k) {
    body << fmt::format("  actuators[{}] = s[{}];  /* {} */\n", k, ctrl.actuator_signals()[k],
                        comment_text(gen.signal_comment(ctrl.actuator_signals()[k])));
  }

  std::ostringstream os;
  os << banner_start(model.controller_source_file(), "reference controller, C99", p);
  os << " * Gains:       " << comment_text(model.options.header_file) << " (provenance and every number)\n";
  os << " *\n";
  os << " * The engine's discrete controller, statement for statement: each sample sets\n"
        " * the signals in feedthrough order (saturation: out = clamp(in), excess = out - in,\n"
        " * fed back to the integrators for back-calculation anti-windup), then advances\n"
        " * every block state x = A x + B u.\n"
        " */\n";
  os << "#include \"" << model.controller_header_file() << "\"\n";
  os << "#include \"" << model.options.header_file << "\"\n\n";
  os << stamp_check(model, p, model.controller_source_file());
  const char* precision = model.options.precision == CPrecision::kFloat ? "FLOAT" : "DOUBLE";
  os << "#if !defined(" << M << "GAINS_PRECISION_" << precision << ")\n";
  os << "#error \"" << model.options.header_file << " was not exported with this controller (prefix "
     << model.options.prefix << ", " << c_type_name(model.options.precision) << ")\"\n";
  os << "#endif\n\n";
  os << "/* Coefficients, row-major, from the gains header's realisations. */\n";
  for (std::size_t bi = 0; bi < ctrl.blocks().size(); ++bi) {
    const auto& b = ctrl.blocks()[bi];
    const std::pair<char, const Eigen::MatrixXd*> mats[] = {{'a', &b.a}, {'b', &b.b}, {'c', &b.c}, {'d', &b.d}};
    for (const auto& [letter, m] : mats) {
      const std::string name = model.blocks[bi].id + "_" + letter;
      if (!gen.used_arrays.count(name)) continue;
      os << "static const " << real << " " << name << "[" << m->size() << "] = " << model.blocks[bi].macro
         << "_SS_" << static_cast<char>(letter - 'a' + 'A') << ";\n";
    }
  }
  os << "\n";
  if (any_saturation) {
    os << "/* As std::clamp: lo below, hi above, otherwise v. */\n";
    os << "static " << real << " " << n << "clamp(" << real << " v, " << real << " lo, " << real
       << " hi) {\n";
    os << "  return v < lo ? lo : (hi < v ? hi : v);\n}\n\n";
  }
  os << "void " << n << "controller_reset(" << state << "* state) {\n";
  os << "  int i;\n";
  os << "  for (i = 0; i < " << std::max(1, model.num_states) << "; ++i) state->x[i] = 0;\n";
  os << "  for (i = 0; i < " << std::max(1, arch.num_signals()) << "; ++i) state->signal[i] = 0;\n";
  os << "}\n\n";
  os << "void " << n << "controller_init(" << state << "* state) { " << n << "controller_reset(state); }\n\n";
  os << "void " << n << "controller_step(" << state << "* state, const " << real << "* commands,\n";
  os << "    const " << real << "* measurements, " << real << "* actuators) {\n";
  os << "  " << real << "* const s = state->signal;\n";
  if (model.num_states > 0) os << "  " << real << "* const x = state->x;\n";
  os << "  (void)commands;\n  (void)measurements;\n  (void)actuators;\n";
  os << body.str();
  os << "}\n";
  return os.str();
}

}  // namespace aerotune::export_detail
