// A state-space model whose matrix entries are functions of named
// parameters (parametric model files, docs/model-format.md): each entry is
// a sum of terms, a term a number times parameters multiplied or divided
// in a written order (`Ab/tau_f`, `-1/tau_f`, `2*Lb`, `Xu + 0.5*Xq`).
// Evaluates (A, B, C, D) at any parameter values and their exact
// derivatives with respect to every parameter.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "aerotune/lti/model_parameter.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune {

// One factor of a term: a parameter (index >= 0) or a number (index -1),
// multiplying or dividing what precedes it.
struct ExpressionFactor {
  int parameter = -1;
  double number = 1.0;  // used when parameter < 0
  bool divide = false;
};

// coefficient, then each factor in order: v = c; v = v * f or v / f.
// Evaluated left to right, so `Ab/tau_f` gives the bits of Ab / tau_f.
struct ExpressionTerm {
  double coefficient = 1.0;
  std::vector<ExpressionFactor> factors;
};

// A sum of terms, added in order (an empty sum is 0).
struct MatrixExpression {
  std::vector<ExpressionTerm> terms;

  double evaluate(const Eigen::VectorXd& values) const;
  // d/d values[parameter], by the product rule over every occurrence.
  double derivative(const Eigen::VectorXd& values, int parameter) const;
  bool depends_on(int parameter) const;
  // The expression as text, parameters named from `names` ("Ab/tau_f").
  std::string text(const std::vector<std::string>& names) const;
};

enum class ModelMatrix { kA, kB, kC, kD };

// One entry of A, B, C or D given by an expression (the others are constant).
struct MatrixEntry {
  ModelMatrix matrix = ModelMatrix::kA;
  int row = 0;
  int col = 0;
  MatrixExpression expression;
};

// d(A, B, C, D) / dp for one parameter, in the model's shapes.
struct StateSpaceDerivative {
  Eigen::MatrixXd da, db, dc, dd;
};

class ParametricStateSpace {
 public:
  ParametricStateSpace() = default;
  // `constant` gives the shapes, sample time, channel names and every entry
  // not in `entries`; each entry's indices are in range and its parameters
  // index `parameters`. Throws InputError otherwise, or when the model at
  // the parameters' values is not a valid StateSpace (a non-finite entry).
  ParametricStateSpace(std::vector<ModelParameter> parameters, StateSpace constant,
                       std::vector<MatrixEntry> entries);

  const std::vector<ModelParameter>& parameters() const { return parameters_; }
  int num_parameters() const { return static_cast<int>(parameters_.size()); }
  // Index of a named parameter; throws InputError with did-you-mean.
  int parameter_index(const std::string& name) const;
  std::vector<std::string> parameter_names() const;
  const std::vector<MatrixEntry>& entries() const { return entries_; }
  // The entries that depend on parameter k (indices into entries()).
  const std::vector<int>& entries_of(int parameter) const { return entries_of_[parameter]; }

  // The parameters' own values, and the model there.
  Eigen::VectorXd values() const { return parameter_values(parameters_); }
  const StateSpace& nominal() const { return nominal_; }
  // The model at `values` (one per parameter); throws InputError when an
  // entry is not finite there (e.g. a time constant of 0 in a divisor).
  StateSpace evaluate(const Eigen::VectorXd& values) const;
  // d(A, B, C, D) / d values[parameter] at `values`; every matrix in the
  // model's shape, zeros where no entry depends on it.
  StateSpaceDerivative derivative(const Eigen::VectorXd& values, int parameter) const;

  // The same structure with the parameters' values replaced (uncertainty
  // and bounds kept), e.g. a sample of the model.
  ParametricStateSpace with_values(const Eigen::VectorXd& values) const;

 private:
  void check_values(const Eigen::VectorXd& values) const;

  std::vector<ModelParameter> parameters_;
  StateSpace constant_;  // every entry not in entries_
  std::vector<MatrixEntry> entries_;
  std::vector<std::vector<int>> entries_of_;
  StateSpace nominal_;
};

}  // namespace aerotune
