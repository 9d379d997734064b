#include "aerotune/lti/parametric_state_space.hpp"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/core/text.hpp"

namespace aerotune {

namespace {

double factor_value(const ExpressionFactor& f, const Eigen::VectorXd& values) {
  return f.parameter >= 0 ? values[f.parameter] : f.number;
}

double term_value(const ExpressionTerm& t, const Eigen::VectorXd& values) {
  double v = t.coefficient;
  for (const ExpressionFactor& f : t.factors) {
    v = f.divide ? v / factor_value(f, values) : v * factor_value(f, values);
  }
  return v;
}

Eigen::MatrixXd& matrix_of(StateSpaceDerivative& d, ModelMatrix m) {
  switch (m) {
    case ModelMatrix::kA: return d.da;
    case ModelMatrix::kB: return d.db;
    case ModelMatrix::kC: return d.dc;
    case ModelMatrix::kD: break;
  }
  return d.dd;
}

const char* matrix_name(ModelMatrix m) {
  switch (m) {
    case ModelMatrix::kA: return "A";
    case ModelMatrix::kB: return "B";
    case ModelMatrix::kC: return "C";
    case ModelMatrix::kD: break;
  }
  return "D";
}

}  // namespace

double MatrixExpression::evaluate(const Eigen::VectorXd& values) const {
  double sum = 0.0;
  for (const ExpressionTerm& t : terms) sum += term_value(t, values);
  return sum;
}

double MatrixExpression::derivative(const Eigen::VectorXd& values, int parameter) const {
  double sum = 0.0;
  for (const ExpressionTerm& t : terms) {
    // Product rule: each occurrence of the parameter differentiated in
    // turn, every other factor as written (d(1/p)/dp = -1/p^2).
    for (std::size_t k = 0; k < t.factors.size(); ++k) {
      if (t.factors[k].parameter != parameter) continue;
      double v = t.coefficient;
      for (std::size_t j = 0; j < t.factors.size(); ++j) {
        const ExpressionFactor& f = t.factors[j];
        const double x = factor_value(f, values);
        if (j == k) {
          if (f.divide) v = -v / (x * x);
        } else {
          v = f.divide ? v / x : v * x;
        }
      }
      sum += v;
    }
  }
  return sum;
}

bool MatrixExpression::depends_on(int parameter) const {
  for (const ExpressionTerm& t : terms) {
    for (const ExpressionFactor& f : t.factors) {
      if (f.parameter == parameter) return true;
    }
  }
  return false;
}

std::string MatrixExpression::text(const std::vector<std::string>& names) const {
  if (terms.empty()) return "0";
  std::string out;
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const ExpressionTerm& t = terms[i];
    double c = t.coefficient;
    if (i > 0) {
      out += c < 0 ? " - " : " + ";
      c = std::abs(c);
    } else if (c < 0 && !t.factors.empty() && c == -1.0) {
      out += "-";
      c = 1.0;
    }
    const bool show_coefficient = c != 1.0 || t.factors.empty() || t.factors[0].divide;
    if (show_coefficient) out += short_number(c);
    for (std::size_t j = 0; j < t.factors.size(); ++j) {
      const ExpressionFactor& f = t.factors[j];
      if (show_coefficient || j > 0) out += f.divide ? "/" : "*";
      out += f.parameter >= 0 ? names[f.parameter] : short_number(f.number);
    }
  }
  return out;
}

ParametricStateSpace::ParametricStateSpace(std::vector<ModelParameter> parameters,
                                           StateSpace constant, std::vector<MatrixEntry> entries)
    : parameters_(std::move(parameters)),
      constant_(std::move(constant)),
      entries_(std::move(entries)),
      entries_of_(parameters_.size()) {
  const int n = constant_.num_states(), m = constant_.num_inputs(), p = constant_.num_outputs();
  for (std::size_t e = 0; e < entries_.size(); ++e) {
    const MatrixEntry& entry = entries_[e];
    const int rows = entry.matrix == ModelMatrix::kA || entry.matrix == ModelMatrix::kB ? n : p;
    const int cols = entry.matrix == ModelMatrix::kA || entry.matrix == ModelMatrix::kC ? n : m;
    if (entry.row < 0 || entry.row >= rows || entry.col < 0 || entry.col >= cols) {
      throw InputError(fmt::format("parametric model: entry {}({}, {}) outside the {} x {} matrix",
                                   matrix_name(entry.matrix), entry.row, entry.col, rows, cols));
    }
    for (const ExpressionTerm& t : entry.expression.terms) {
      for (const ExpressionFactor& f : t.factors) {
        if (f.parameter >= static_cast<int>(parameters_.size())) {
          throw InputError(fmt::format("parametric model: entry {}({}, {}) names parameter {} of {}",
                                       matrix_name(entry.matrix), entry.row, entry.col,
                                       f.parameter, parameters_.size()));
        }
      }
    }
    for (std::size_t k = 0; k < parameters_.size(); ++k) {
      if (entry.expression.depends_on(static_cast<int>(k))) entries_of_[k].push_back(static_cast<int>(e));
    }
  }
  nominal_ = evaluate(values());
}

int ParametricStateSpace::parameter_index(const std::string& name) const {
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    if (parameters_[i].name == name) return static_cast<int>(i);
  }
  throw InputError(fmt::format("unknown model parameter '{}'{}", name,
                               did_you_mean(name, parameter_names())));
}

std::vector<std::string> ParametricStateSpace::parameter_names() const {
  std::vector<std::string> out;
  for (const ModelParameter& p : parameters_) out.push_back(p.name);
  return out;
}

void ParametricStateSpace::check_values(const Eigen::VectorXd& values) const {
  if (values.size() != num_parameters()) {
    throw InputError(fmt::format("parametric model: {} values given for {} parameters",
                                 values.size(), num_parameters()));
  }
}

StateSpace ParametricStateSpace::evaluate(const Eigen::VectorXd& values) const {
  check_values(values);
  Eigen::MatrixXd a = constant_.a(), b = constant_.b(), c = constant_.c(), d = constant_.d();
  for (const MatrixEntry& e : entries_) {
    const double v = e.expression.evaluate(values);
    if (!std::isfinite(v)) {
      throw InputError(fmt::format(
          "parametric model: {} row {}, column {} = {} is not finite at these parameter values",
          matrix_name(e.matrix), e.row + 1, e.col + 1, e.expression.text(parameter_names())));
    }
    switch (e.matrix) {
      case ModelMatrix::kA: a(e.row, e.col) = v; break;
      case ModelMatrix::kB: b(e.row, e.col) = v; break;
      case ModelMatrix::kC: c(e.row, e.col) = v; break;
      case ModelMatrix::kD: d(e.row, e.col) = v; break;
    }
  }
  return StateSpace(std::move(a), std::move(b), std::move(c), std::move(d),
                    constant_.sample_time(), constant_.states(), constant_.inputs(),
                    constant_.outputs());
}

StateSpaceDerivative ParametricStateSpace::derivative(const Eigen::VectorXd& values,
                                                      int parameter) const {
  check_values(values);
  const int n = constant_.num_states(), m = constant_.num_inputs(), p = constant_.num_outputs();
  StateSpaceDerivative d{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, m),
                         Eigen::MatrixXd::Zero(p, n), Eigen::MatrixXd::Zero(p, m)};
  for (const int e : entries_of_[parameter]) {
    const MatrixEntry& entry = entries_[e];
    matrix_of(d, entry.matrix)(entry.row, entry.col) = entry.expression.derivative(values, parameter);
  }
  return d;
}

ParametricStateSpace ParametricStateSpace::with_values(const Eigen::VectorXd& values) const {
  check_values(values);
  std::vector<ModelParameter> parameters = parameters_;
  for (std::size_t i = 0; i < parameters.size(); ++i) parameters[i].value = values[static_cast<Eigen::Index>(i)];
  return ParametricStateSpace(std::move(parameters), constant_, entries_);
}

}  // namespace aerotune
