#include "aerotune/ident/fit_model.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

namespace {

int index_of(const std::vector<std::string>& names, const std::string& name, const char* what) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  throw InputError(fmt::format("unknown {} '{}'{}", what, name, did_you_mean(name, names)));
}

void check_names(const std::vector<std::string>& names, const char* what) {
  std::set<std::string> seen;
  for (const auto& n : names) {
    if (n.empty()) throw InputError(fmt::format("model: an empty {} name", what));
    if (!seen.insert(n).second) throw InputError(fmt::format("model: {} '{}' appears twice", what, n));
  }
}

void check_shape(const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols, const char* what,
                 const std::string& context) {
  if (m.rows() != rows || m.cols() != cols) {
    throw InputError(fmt::format("model: {}{} is {} x {}, expected {} x {}", what, context, m.rows(),
                                 m.cols(), rows, cols));
  }
}

std::vector<std::string> parameter_names(const FitModel& model) {
  std::vector<std::string> names;
  for (const auto& p : model.parameters) names.push_back(p.name);
  return names;
}

}  // namespace

Eigen::VectorXd FitModel::values() const {
  Eigen::VectorXd v(num_parameters());
  for (int k = 0; k < num_parameters(); ++k) v[k] = parameters[k].value;
  return v;
}

std::vector<int> FitModel::free_parameters() const {
  std::vector<int> free;
  for (int k = 0; k < num_parameters(); ++k) {
    if (parameters[k].free) free.push_back(k);
  }
  return free;
}

double FitModel::delay(const Eigen::VectorXd& values, int input) const {
  if (input_delays.empty() || input_delays[input] < 0) return 0.0;
  return values[input_delays[input]];
}

int FitModel::input_index(const std::string& name) const { return index_of(inputs, name, "input"); }
int FitModel::output_index(const std::string& name) const { return index_of(outputs, name, "output"); }
int FitModel::parameter_index(const std::string& name) const {
  return index_of(parameter_names(*this), name, "parameter");
}

void FitModel::validate() const {
  if (!matrices || !derivative) throw InputError("model: the matrices and derivative callbacks are required");
  if (inputs.empty() || outputs.empty()) throw InputError("model: it needs at least one input and one output");
  check_names(inputs, "input");
  check_names(outputs, "output");
  check_names(parameter_names(*this), "parameter");
  for (const auto& p : parameters) {
    if (!std::isfinite(p.value)) throw InputError(fmt::format("model: parameter '{}' has no finite value", p.name));
    if (std::isnan(p.lower) || std::isnan(p.upper) || p.lower > p.upper) {
      throw InputError(fmt::format("model: parameter '{}' has bounds [{}, {}]", p.name, p.lower, p.upper));
    }
    if (p.value < p.lower || p.value > p.upper) {
      throw InputError(fmt::format("model: parameter '{}' = {} lies outside its bounds [{}, {}]", p.name,
                                   p.value, p.lower, p.upper));
    }
  }
  if (!input_delays.empty()) {
    if (input_delays.size() != inputs.size()) {
      throw InputError(fmt::format("model: {} input delays for {} inputs", input_delays.size(), inputs.size()));
    }
    for (std::size_t j = 0; j < inputs.size(); ++j) {
      const int k = input_delays[j];
      if (k < -1 || k >= num_parameters()) {
        throw InputError(fmt::format("model: the delay of input '{}' names parameter {} of {}", inputs[j], k,
                                     num_parameters()));
      }
      if (k >= 0 && parameters[k].value < 0.0) {
        throw InputError(fmt::format("model: the delay of input '{}', parameter '{}', is negative ({} s)",
                                     inputs[j], parameters[k].name, parameters[k].value));
      }
    }
  }
  const Eigen::VectorXd v = values();
  const ModelMatrices m = evaluate(v);
  for (int k = 0; k < num_parameters(); ++k) {
    const ModelMatrices d = derivative(v, k);
    const std::string context = fmt::format(" derivative by '{}'", parameters[k].name);
    if (d.a.size() > 0) check_shape(d.a, m.a.rows(), m.a.cols(), "A", context);
    if (d.b.size() > 0) check_shape(d.b, m.b.rows(), m.b.cols(), "B", context);
    if (d.c.size() > 0) check_shape(d.c, m.c.rows(), m.c.cols(), "C", context);
    if (d.d.size() > 0) check_shape(d.d, m.d.rows(), m.d.cols(), "D", context);
  }
}

ModelMatrices FitModel::evaluate(const Eigen::VectorXd& values) const {
  if (values.size() != num_parameters()) {
    throw InputError(fmt::format("model: {} parameter values for {} parameters", values.size(), num_parameters()));
  }
  ModelMatrices m = matrices(values);
  const Eigen::Index n = m.a.rows();
  const auto nu = static_cast<Eigen::Index>(inputs.size());
  const auto ny = static_cast<Eigen::Index>(outputs.size());
  check_shape(m.a, n, n, "A", "");
  check_shape(m.b, n, nu, "B", "");
  check_shape(m.c, ny, n, "C", "");
  check_shape(m.d, ny, nu, "D", "");
  if (!m.a.allFinite() || !m.b.allFinite() || !m.c.allFinite() || !m.d.allFinite()) {
    throw NumericalError("model: a matrix entry is not finite at these parameter values");
  }
  return m;
}

}  // namespace aerotune
