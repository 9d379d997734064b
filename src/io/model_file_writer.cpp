#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "aerotune/io/model_file.hpp"

namespace aerotune {

namespace {

// Shortest text that reads back to the same double.
std::string number(double v) { return fmt::format("{}", v); }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// A term with |coefficient| = c (the sign written by the caller), in the
// grammar of io/matrix_expression.hpp: the leading number is the
// coefficient, then the factors in order.
std::string term_text(double c, const ExpressionTerm& t, const std::vector<std::string>& names) {
  std::string out;
  std::vector<ExpressionFactor> factors = t.factors;
  for (ExpressionFactor& f : factors) {
    if (f.parameter < 0 && f.number < 0.0) {  // the grammar's numbers are unsigned
      f.number = -f.number;
      c = -c;
    }
  }
  const bool show = c != 1.0 || factors.empty() || factors[0].divide;
  if (c == -1.0 && !factors.empty() && !factors[0].divide) {
    out = "-";
  } else if (show) {
    out = number(c);
  }
  for (std::size_t j = 0; j < factors.size(); ++j) {
    const ExpressionFactor& f = factors[j];
    if (j > 0 || (show && out != "-")) out += f.divide ? "/" : "*";
    out += f.parameter >= 0 ? names[static_cast<std::size_t>(f.parameter)] : number(f.number);
  }
  return out;
}

std::string expression_text(const MatrixExpression& e, const std::vector<std::string>& names) {
  if (e.terms.empty()) return "0";
  std::string out;
  for (std::size_t i = 0; i < e.terms.size(); ++i) {
    const ExpressionTerm& t = e.terms[i];
    if (i == 0) {
      out += term_text(t.coefficient, t, names);
    } else {
      // "a - -2*b" does not parse: the sign goes between the terms.
      std::string text = term_text(t.coefficient, t, names);
      if (!text.empty() && text[0] == '-') {
        out += " - " + text.substr(1);
      } else {
        out += " + " + text;
      }
    }
  }
  return out;
}

std::string channels_text(const char* key, const Channels& channels, const std::vector<std::string>& descriptions) {
  std::string out = fmt::format("{}:\n", key);
  if (channels.empty()) return fmt::format("{}: []\n", key);
  for (std::size_t i = 0; i < channels.size(); ++i) {
    out += fmt::format("  - {{name: {}", channels[i].name);
    if (!channels[i].unit.empty()) out += ", unit: " + quoted(channels[i].unit);
    if (i < descriptions.size() && !descriptions[i].empty()) out += ", description: " + quoted(descriptions[i]);
    out += "}\n";
  }
  return out;
}

std::string parameter_text(const ModelParameter& p) {
  std::vector<std::string> fields = {"value: " + number(p.value)};
  if (!p.unit.empty()) fields.push_back("unit: " + quoted(p.unit));
  if (!p.description.empty()) fields.push_back("description: " + quoted(p.description));
  if (std::isfinite(p.lower)) fields.push_back("lower: " + number(p.lower));
  if (std::isfinite(p.upper)) fields.push_back("upper: " + number(p.upper));
  if (!p.free) fields.push_back("free: false");
  if (p.stage == FitStage::kTime) fields.push_back("stage: time");
  const ParameterUncertainty& u = p.uncertainty;
  if (u.kind == UncertaintyKind::kRange) {
    fields.push_back(fmt::format("range: [{}, {}]", number(u.lower), number(u.upper)));
  } else if (u.kind == UncertaintyKind::kNormal) {
    fields.push_back("sd: " + number(u.sd));
    if (u.box_sigmas != ParameterUncertainty{}.box_sigmas) fields.push_back("box_sigmas: " + number(u.box_sigmas));
  }
  return fmt::format("  {}: {{{}}}\n", p.name, fmt::join(fields, ", "));
}

std::string matrix_text(const char* key, const Eigen::MatrixXd& constant, ModelMatrix which,
                        const ParametricStateSpace* parametric) {
  if (constant.rows() == 0 || constant.cols() == 0) return fmt::format("{}: []\n", key);
  std::vector<std::vector<std::string>> cells(static_cast<std::size_t>(constant.rows()),
                                              std::vector<std::string>(static_cast<std::size_t>(constant.cols())));
  for (Eigen::Index i = 0; i < constant.rows(); ++i) {
    for (Eigen::Index j = 0; j < constant.cols(); ++j) cells[i][j] = number(constant(i, j));
  }
  if (parametric) {
    const std::vector<std::string> names = parametric->parameter_names();
    for (const MatrixEntry& e : parametric->entries()) {
      if (e.matrix == which) cells[e.row][e.col] = quoted(expression_text(e.expression, names));
    }
  }
  std::string out = fmt::format("{}:\n", key);
  for (const auto& row : cells) out += fmt::format("  - [{}]\n", fmt::join(row, ", "));
  return out;
}

}  // namespace

std::string model_file_text(const Model& model, const std::string& header) {
  std::string out;
  if (!header.empty()) {
    std::size_t start = 0;
    while (start <= header.size()) {
      const std::size_t end = header.find('\n', start);
      const std::string line = header.substr(start, end == std::string::npos ? std::string::npos : end - start);
      out += line.empty() ? "#\n" : "# " + line + "\n";
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  out += fmt::format("format: {}\n", kModelFormat);
  out += "name: " + quoted(model.name) + "\n";
  const ModelMetadata& md = model.metadata;
  if (!md.vehicle.empty() || !md.condition.empty() || !md.source.empty() || !md.description.empty() ||
      !md.extra.empty()) {
    out += "metadata:\n";
    if (!md.vehicle.empty()) out += "  vehicle: " + quoted(md.vehicle) + "\n";
    if (!md.condition.empty()) out += "  condition: " + quoted(md.condition) + "\n";
    if (!md.source.empty()) out += "  source: " + quoted(md.source) + "\n";
    if (!md.description.empty()) out += "  description: " + quoted(md.description) + "\n";
    if (!md.extra.empty()) {
      out += "  extra:\n";
      for (const auto& [key, value] : md.extra) out += fmt::format("    {}: {}\n", quoted(key), quoted(value));
    }
  }
  const StateSpace& s = model.system;
  out += fmt::format("sample_time: {}\n", number(s.sample_time()));
  out += channels_text("states", s.states(), model.state_descriptions);
  out += channels_text("inputs", s.inputs(), model.input_descriptions);
  out += channels_text("outputs", s.outputs(), model.output_descriptions);
  const ParametricStateSpace* parametric = model.parametric ? &*model.parametric : nullptr;
  if (parametric) {
    out += "parameters:\n";
    for (const ModelParameter& p : parametric->parameters()) out += parameter_text(p);
  }
  out += matrix_text("A", s.a(), ModelMatrix::kA, parametric);
  out += matrix_text("B", s.b(), ModelMatrix::kB, parametric);
  out += matrix_text("C", s.c(), ModelMatrix::kC, parametric);
  out += matrix_text("D", s.d(), ModelMatrix::kD, parametric);
  return out;
}

}  // namespace aerotune
