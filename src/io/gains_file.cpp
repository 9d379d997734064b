#include "aerotune/io/gains_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <fstream>
#include <sstream>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/io/text_file.hpp"
#include "aerotune/io/yaml_node.hpp"

namespace aerotune {

std::string content_hash(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64-bit offset basis
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;  // FNV prime
  }
  return fmt::format("fnv1a64:{:016x}", h);
}

namespace {

// Shortest text that reads back to the same double; YAML spellings for inf.
std::string yaml_number(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return fmt::format("{}", v);
}

// Quoted YAML string (double quotes, escaped).
std::string yaml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string format_gains_file(const GainsFile& g) {
  std::ostringstream os;
  os << "# aerotune gains file (docs/gains-format.md)\n";
  os << "format: aerotune-gains/1\n";
  os << "provenance:\n";
  os << "  spec: " << yaml_string(g.spec_path) << "\n";
  os << "  spec_hash: " << yaml_string(g.spec_hash) << "\n";
  os << "  models: [";
  for (std::size_t i = 0; i < g.models.size(); ++i) os << (i ? ", " : "") << yaml_string(g.models[i]);
  os << "]\n";
  os << "  engine: " << yaml_string(g.engine_version) << "\n";
  if (g.seed) os << "  seed: " << *g.seed << "\n";
  if (!g.backend.empty()) os << "  backend: " << yaml_string(g.backend) << "\n";
  if (!g.created_utc.empty()) os << "  created: " << yaml_string(g.created_utc) << "\n";
  if (g.soft || g.hard || g.feasible) {
    os << "result:\n";
    if (g.soft) os << "  soft: " << yaml_number(*g.soft) << "\n";
    if (g.hard) os << "  hard: " << yaml_number(*g.hard) << "\n";
    if (g.feasible) os << "  feasible: " << (*g.feasible ? "true" : "false") << "\n";
  }
  if (!g.command_filters.empty()) {
    os << "command_filters:\n";
    for (const auto& cf : g.command_filters) {
      os << "  " << cf.axis << ": {wn_hz: " << yaml_number(cf.wn_hz)
         << ", zeta: " << yaml_number(cf.zeta) << "}\n";
    }
  }
  if (!g.worst_case_models.empty()) {
    os << "worst_case_models:\n";
    for (const ModelSampleRecord& m : g.worst_case_models) {
      os << "  - {name: " << yaml_string(m.name) << ", of: " << yaml_string(m.of) << ", values: {";
      for (std::size_t i = 0; i < m.values.size(); ++i) {
        os << (i ? ", " : "") << m.values[i].first << ": " << yaml_number(m.values[i].second);
      }
      os << "}}\n";
    }
  }
  os << "parameters:\n";
  for (const auto& [name, value] : g.parameters) os << "  " << name << ": " << yaml_number(value) << "\n";
  if (!g.goals.empty()) {
    os << "goals:\n";
    for (const auto& r : g.goals) {
      os << "  - {name: " << yaml_string(r.name) << ", kind: " << yaml_string(r.kind)
         << ", model: " << yaml_string(r.model) << ", hard: " << (r.hard ? "true" : "false")
         << ", value: " << yaml_number(r.value) << "}\n";
    }
  }
  return os.str();
}

GainsFile parse_gains_file(const std::string& text, const std::string& source) {
  const io::YamlNode root = io::YamlNode::load_string(text, source);
  if (!root.is_map()) root.fail("a gains file is a map with 'parameters'");
  root.check_keys({"format", "provenance", "result", "command_filters", "worst_case_models",
                   "parameters", "goals"});
  GainsFile g;
  if (auto f = root.optional("format")) {
    if (f->as_string() != "aerotune-gains/1") {
      f->fail(fmt::format("unsupported format '{}' (this engine reads aerotune-gains/1)", f->as_string()));
    }
  }
  if (auto p = root.optional("provenance")) {
    p->check_keys({"spec", "spec_hash", "models", "engine", "seed", "backend", "created"});
    g.spec_path = p->get_string("spec", "");
    g.spec_hash = p->get_string("spec_hash", "");
    if (auto m = p->optional("models")) g.models = m->as_string_vector();
    g.engine_version = p->get_string("engine", "");
    if (auto s = p->optional("seed")) {
      const long long v = s->as_int();
      if (v < 0) s->fail("seed must be >= 0");
      g.seed = static_cast<std::uint64_t>(v);
    }
    g.backend = p->get_string("backend", "");
    g.created_utc = p->get_string("created", "");
  }
  if (auto r = root.optional("result")) {
    r->check_keys({"soft", "hard", "feasible"});
    if (auto v = r->optional("soft")) g.soft = v->as_double();
    if (auto v = r->optional("hard")) g.hard = v->as_double();
    if (auto v = r->optional("feasible")) g.feasible = v->as_bool();
  }
  if (auto c = root.optional("command_filters")) {
    for (const auto& [axis, node] : c->entries()) {
      node.check_keys({"wn_hz", "zeta"});
      g.command_filters.push_back({axis, node.required("wn_hz").as_finite_double(),
                                   node.required("zeta").as_finite_double(), node.where()});
    }
  }
  if (auto w = root.optional("worst_case_models")) {
    for (const auto& node : w->elements()) {
      node.check_keys({"name", "of", "values"});
      ModelSampleRecord m;
      m.location = node.where();
      m.name = node.required("name").as_string();
      m.of = node.required("of").as_string();
      const io::YamlNode values = node.required("values");
      values.expect_map();
      for (const auto& [name, v] : values.entries()) m.values.emplace_back(name, v.as_finite_double());
      g.worst_case_models.push_back(std::move(m));
    }
  }
  const io::YamlNode params = root.required("parameters");
  if (!params.is_map()) params.fail("expected a map of parameter name to value");
  g.parameters_line = params.line();
  for (const auto& [name, node] : params.entries()) {
    g.parameters.emplace_back(name, node.as_finite_double());
    g.parameter_lines.push_back(node.line());
  }
  if (auto goals = root.optional("goals")) {
    for (const auto& node : goals->elements()) {
      node.check_keys({"name", "kind", "model", "hard", "value"});
      GoalRecord r;
      r.name = node.get_string("name", "");
      r.kind = node.get_string("kind", "");
      r.model = node.get_string("model", "");
      r.hard = node.get_bool("hard", false);
      r.value = node.get_double("value", std::nan(""));
      g.goals.push_back(r);
    }
  }
  return g;
}

GainsFile load_gains_file(const std::string& path) {
  return parse_gains_file(read_text_file(path, "gains file"), path);
}

void apply_gains(const GainsFile& gains, const std::string& source, Architecture& arch) {
  Architecture trial = arch;  // all or nothing
  std::vector<bool> seen(arch.num_parameters(), false);
  std::vector<std::string> names;
  for (int i = 0; i < arch.num_parameters(); ++i) names.push_back(arch.parameter_ref(i).name);
  // "file:line" of entry p (or of `parameters:` for p < 0), as the file gives it.
  const auto at = [&](int p) {
    const int line = p < 0 ? gains.parameters_line
                           : (static_cast<std::size_t>(p) < gains.parameter_lines.size()
                                  ? gains.parameter_lines[static_cast<std::size_t>(p)]
                                  : 0);
    return line > 0 ? fmt::format("{}:{}", source, line) : source;
  };
  for (std::size_t p = 0; p < gains.parameters.size(); ++p) {
    const auto& [name, value] = gains.parameters[p];
    const std::string where = at(static_cast<int>(p));
    int index = -1;
    try {
      index = arch.parameter_index(name);
    } catch (const InputError&) {
      throw InputError(fmt::format("{}: parameters.{}: the spec has no parameter '{}'{}", where,
                                   name, name, did_you_mean(name, names)));
    }
    if (!std::isfinite(value)) {
      throw InputError(fmt::format("{}: parameters.{}: value is not finite", where, name));
    }
    try {
      trial.set_parameter(index, value);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: parameters.{}: {}", where, name, e.what()));
    }
    seen[index] = true;
  }
  // The command filters name axes of the spec, like everything else.
  std::vector<std::string> axes;
  for (const AxisSpec& axis : arch.diagram().axes) axes.push_back(axis.name);
  for (const CommandFilterRecord& cf : gains.command_filters) {
    if (std::find(axes.begin(), axes.end(), cf.axis) == axes.end()) {
      throw InputError(fmt::format("{}: the spec has no axis '{}'{}",
                                   cf.location.empty() ? source + ": command_filters." + cf.axis
                                                       : cf.location,
                                   cf.axis, did_you_mean(cf.axis, axes)));
    }
  }
  std::vector<std::string> missing;
  for (int i : arch.tunable_parameters()) {
    if (!seen[i]) missing.push_back(names[i]);
  }
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw InputError(fmt::format("{}: parameters: missing tunable parameter(s) {} (the gains file "
                                 "does not match the spec)",
                                 at(-1), list));
  }
  arch = std::move(trial);
}

GainsFile gains_from_architecture(const Architecture& arch) {
  GainsFile g;
  for (int m = 0; m < arch.num_models(); ++m) g.models.push_back(arch.model_name(m));
  for (int i = 0; i < arch.num_parameters(); ++i) {
    g.parameters.emplace_back(arch.parameter_ref(i).name, arch.parameter(i).value);
  }
  const Diagram& d = arch.diagram();
  for (const auto& loop : d.axes) {
    if (loop.command_filter.empty()) continue;
    for (const auto& inst : d.blocks) {
      if (inst.block->name() != loop.command_filter) continue;
      const Block& cf = *inst.block;
      CommandFilterRecord record;
      record.axis = loop.name;
      record.wn_hz = cf.parameters()[cf.parameter_index("wn")].value;
      record.zeta = cf.parameters()[cf.parameter_index("zeta")].value;
      g.command_filters.push_back(record);
    }
  }
  return g;
}

}  // namespace aerotune
