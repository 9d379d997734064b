#include "aerotune/ident/model_frequency_response.hpp"

#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <limits>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

using Complex = std::complex<double>;

template <typename Entry>
void collect(const Eigen::MatrixXd& m, std::vector<Entry>& out) {
  out.clear();
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (m(i, j) != 0.0) out.push_back({static_cast<int>(i), static_cast<int>(j), m(i, j)});
    }
  }
}

}  // namespace

ModelFrequencyResponseEvaluator::ModelFrequencyResponseEvaluator(const FitModel& model,
                                                                 std::vector<int> parameters)
    : model_(model), parameters_(std::move(parameters)) {
  for (int k : parameters_) {
    if (k < 0 || k >= model.num_parameters()) {
      throw InputError(fmt::format("model: no parameter {} to differentiate by ({} parameters)", k,
                                   model.num_parameters()));
    }
  }
  derivatives_.resize(parameters_.size());
  delay_input_of_.assign(parameters_.size(), -1);
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    for (std::size_t j = 0; j < model.input_delays.size(); ++j) {
      if (model.input_delays[j] == parameters_[i]) {
        if (delay_input_of_[i] >= 0) {
          throw InputError(fmt::format("model: parameter '{}' is the delay of two inputs",
                                       model.parameters[parameters_[i]].name));
        }
        delay_input_of_[i] = static_cast<int>(j);
      }
    }
  }
}

void ModelFrequencyResponseEvaluator::set_values(const Eigen::VectorXd& values) {
  m_ = model_.evaluate(values);
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    const ModelMatrices d = model_.derivative(values, parameters_[i]);
    collect(d.a, derivatives_[i].a);
    collect(d.b, derivatives_[i].b);
    collect(d.c, derivatives_[i].c);
    collect(d.d, derivatives_[i].d);
  }
  delays_.assign(model_.inputs.size(), 0.0);
  for (std::size_t j = 0; j < delays_.size(); ++j) delays_[j] = model_.delay(values, static_cast<int>(j));
}

bool ModelFrequencyResponseEvaluator::at_rad_s(double w, ModelFrequencyResponse& out, bool derivatives) const {
  const Eigen::Index n = m_.a.rows();
  const Eigen::Index nu = m_.b.cols();
  const Eigen::Index ny = m_.c.rows();
  Eigen::MatrixXcd x;  // R B, n x nu
  Eigen::MatrixXcd y;  // C R, ny x n
  if (n > 0) {
    Eigen::MatrixXcd m = -m_.a.cast<Complex>();
    m.diagonal().array() += Complex(0.0, w);
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(m);
    // A pole on (or within rounding of) jw: the response is unbounded.
    if (!(lu.rcond() > 1e3 * std::numeric_limits<double>::epsilon())) {
      out.g.setConstant(ny, nu, Complex(std::numeric_limits<double>::infinity(), 0.0));
      return false;
    }
    const Eigen::MatrixXcd r = lu.inverse();  // both R B and C R are needed
    x = r * m_.b.cast<Complex>();
    y = m_.c.cast<Complex>() * r;
    out.g = m_.c.cast<Complex>() * x + m_.d.cast<Complex>();
  } else {
    out.g = m_.d.cast<Complex>();
  }
  Eigen::VectorXcd e(nu);
  for (Eigen::Index j = 0; j < nu; ++j) e[j] = std::polar(1.0, -w * delays_[j]);
  if (derivatives) {
    out.dg.resize(parameters_.size());
    for (std::size_t i = 0; i < parameters_.size(); ++i) {
      const SparseDerivative& d = derivatives_[i];
      Eigen::MatrixXcd& dg = out.dg[i];
      dg.setZero(ny, nu);
      for (const Entry& t : d.c) dg.row(t.row) += t.value * x.row(t.col);
      for (const Entry& t : d.a) dg += t.value * y.col(t.row) * x.row(t.col);
      for (const Entry& t : d.b) dg.col(t.col) += t.value * y.col(t.row);
      for (const Entry& t : d.d) dg(t.row, t.col) += t.value;
      dg = dg * e.asDiagonal();
    }
  }
  out.g = out.g * e.asDiagonal();
  if (derivatives) {
    for (std::size_t i = 0; i < parameters_.size(); ++i) {
      const int j = delay_input_of_[i];
      if (j >= 0) out.dg[i].col(j) += Complex(0.0, -w) * out.g.col(j);
    }
  }
  return out.g.allFinite();
}

}  // namespace aerotune
