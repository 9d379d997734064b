#include "record_simulator.hpp"

#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

Eigen::MatrixXd or_zero(const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols) {
  return m.size() == 0 ? Eigen::MatrixXd::Zero(rows, cols) : m;
}

void check_record(const FitModel& model, const TimeRecord& record, Eigen::Index measured, const RecordOffsets& offsets) {
  const auto nu = static_cast<Eigen::Index>(model.inputs.size());
  const std::string name = record.name.empty() ? std::string("a record") : fmt::format("record '{}'", record.name);
  if (!(record.sample_time > 0.0) || !std::isfinite(record.sample_time)) {
    throw InputError(fmt::format("{}: sample time {} s is not positive", name, record.sample_time));
  }
  if (record.inputs.cols() != nu) {
    throw InputError(fmt::format("{}: {} input columns for the model's {} inputs", name, record.inputs.cols(), nu));
  }
  if (record.inputs.rows() < 2) throw InputError(fmt::format("{}: {} samples, at least 2 needed", name, record.inputs.rows()));
  if (record.outputs.size() > 0 && (record.outputs.rows() != record.inputs.rows() || record.outputs.cols() != measured)) {
    throw InputError(fmt::format("{}: outputs are {} x {}, expected {} x {}", name, record.outputs.rows(),
                                 record.outputs.cols(), record.inputs.rows(), measured));
  }
  if (!record.inputs.allFinite() || !record.outputs.allFinite()) {
    throw InputError(fmt::format("{}: a sample is not finite", name));
  }
  if (offsets.input_bias.size() != 0 && offsets.input_bias.size() != nu) {
    throw InputError(fmt::format("{}: {} input biases for {} inputs", name, offsets.input_bias.size(), nu));
  }
  if (offsets.output_shift.size() != 0 && offsets.output_shift.size() != measured) {
    throw InputError(fmt::format("{}: {} output shifts for {} outputs", name, offsets.output_shift.size(), measured));
  }
}

}  // namespace

FirstOrderHold first_order_hold(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double t) {
  const Eigen::Index n = a.rows();
  const Eigen::Index m = b.cols();
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(n + 2 * m, n + 2 * m);
  big.topLeftCorner(n, n) = a * t;
  big.block(0, n, n, m) = b * t;
  big.block(n, n + m, m, m).setIdentity();
  // exp(M T) with M's identity block scaled by T: [[A T, B T, 0], [0, 0, I], [0, 0, 0]]
  // gives F2 / T directly (F2 = int_0^T e^{A(T-s)} B s ds).
  const Eigen::MatrixXd e = big.exp();
  return {e.topLeftCorner(n, n), e.block(0, n, n, m), e.block(0, n + m, n, m)};
}

Eigen::MatrixXd delayed_inputs(const Eigen::MatrixXd& inputs, double sample_time, const std::vector<double>& delays,
                               const Eigen::VectorXd& bias) {
  Eigen::MatrixXd u = inputs;
  const Eigen::Index samples = inputs.rows();
  for (Eigen::Index j = 0; j < inputs.cols(); ++j) {
    const double shift = delays.empty() ? 0.0 : delays[j] / sample_time;
    if (shift > 0.0) {
      for (Eigen::Index k = 0; k < samples; ++k) {
        const double q = static_cast<double>(k) - shift;
        if (q <= 0.0) {
          u(k, j) = inputs(0, j);
        } else {
          const auto lo = static_cast<Eigen::Index>(std::floor(q));
          const double f = q - static_cast<double>(lo);
          u(k, j) = f == 0.0 ? inputs(lo, j) : (1.0 - f) * inputs(lo, j) + f * inputs(lo + 1, j);
        }
      }
    }
    if (bias.size() > 0) u.col(j).array() += bias[j];
  }
  return u;
}

RecordSimulator::RecordSimulator(const FitModel& model, std::vector<int> outputs, std::vector<int> parameters)
    : model_(model), outputs_(std::move(outputs)), parameters_(std::move(parameters)) {
  for (int k : parameters_) {
    for (std::size_t j = 0; j < model.input_delays.size(); ++j) {
      if (model.input_delays[j] == k) {
        throw InputError(fmt::format("parameter '{}' is the delay of input '{}': a delay is not fitted in the time "
                                     "domain (fit it to the frequency responses)",
                                     model.parameters[k].name, model.inputs[j]));
      }
    }
  }
}

void RecordSimulator::simulate(const Eigen::VectorXd& values, const TimeRecord& record, const RecordOffsets& offsets,
                               bool derivatives, RecordResponse& out) const {
  const auto measured = static_cast<Eigen::Index>(outputs_.size());
  check_record(model_, record, measured, offsets);
  const ModelMatrices m = model_.evaluate(values);
  const Eigen::Index n = m.a.rows();
  const Eigen::Index nu = m.b.cols();
  const Eigen::Index samples = record.inputs.rows();
  const double t = record.sample_time;
  std::vector<double> delays(nu);
  for (Eigen::Index j = 0; j < nu; ++j) delays[j] = model_.delay(values, static_cast<int>(j));
  const Eigen::MatrixXd u = delayed_inputs(record.inputs, t, delays, offsets.input_bias);

  Eigen::MatrixXd c(measured, n), d(measured, nu);
  for (Eigen::Index o = 0; o < measured; ++o) {
    c.row(o) = m.c.row(outputs_[o]);
    d.row(o) = m.d.row(outputs_[o]);
  }
  const FirstOrderHold hold = first_order_hold(m.a, m.b, t);
  out.y.resize(samples, measured);
  Eigen::MatrixXd x_history(samples, n);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < samples; ++k) {
    x_history.row(k) = x.transpose();
    out.y.row(k) = (c * x + d * u.row(k).transpose()).transpose();
    if (k + 1 < samples) {
      x = hold.phi * x + hold.g1 * u.row(k).transpose() + hold.g2_over_t * (u.row(k + 1) - u.row(k)).transpose();
    }
  }
  if (offsets.output_shift.size() > 0) out.y.rowwise() += offsets.output_shift.transpose();
  if (!out.y.allFinite()) throw NumericalError(fmt::format("record '{}': the simulation diverged", record.name));
  if (!derivatives) return;

  out.dy.resize(parameters_.size());
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    const ModelMatrices dm = model_.derivative(values, parameters_[i]);
    const Eigen::MatrixXd da = or_zero(dm.a, n, n), db = or_zero(dm.b, n, nu);
    const Eigen::MatrixXd dc = or_zero(dm.c, m.c.rows(), n), dd = or_zero(dm.d, m.d.rows(), nu);
    Eigen::MatrixXd a2 = Eigen::MatrixXd::Zero(2 * n, 2 * n), b2(2 * n, nu);
    a2.topLeftCorner(n, n) = m.a;
    a2.bottomLeftCorner(n, n) = da;
    a2.bottomRightCorner(n, n) = m.a;
    b2.topRows(n) = m.b;
    b2.bottomRows(n) = db;
    const FirstOrderHold h2 = first_order_hold(a2, b2, t);
    Eigen::MatrixXd& dy = out.dy[i];
    dy.resize(samples, measured);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(2 * n);
    for (Eigen::Index k = 0; k < samples; ++k) {
      for (Eigen::Index o = 0; o < measured; ++o) {
        dy(k, o) = c.row(o).dot(z.tail(n)) + dc.row(outputs_[o]).dot(z.head(n)) + dd.row(outputs_[o]).dot(u.row(k));
      }
      if (k + 1 < samples) {
        z = h2.phi * z + h2.g1 * u.row(k).transpose() + h2.g2_over_t * (u.row(k + 1) - u.row(k)).transpose();
      }
    }
  }
  // The response to a unit constant on input j from rest.
  out.dy_dbias.resize(nu);
  for (Eigen::Index j = 0; j < nu; ++j) {
    Eigen::MatrixXd& dy = out.dy_dbias[j];
    dy.resize(samples, measured);
    Eigen::VectorXd xb = Eigen::VectorXd::Zero(n);
    for (Eigen::Index k = 0; k < samples; ++k) {
      dy.row(k) = (c * xb + d.col(j)).transpose();
      xb = hold.phi * xb + hold.g1.col(j);
    }
  }
}

Eigen::MatrixXd simulate_record(const FitModel& model, const Eigen::VectorXd& values, const TimeRecord& record,
                                const std::vector<std::string>& outputs, const RecordOffsets& offsets) {
  std::vector<int> indices;
  for (const auto& o : outputs) indices.push_back(model.output_index(o));
  RecordSimulator simulator(model, indices, {});
  RecordResponse out;
  simulator.simulate(values, record, offsets, false, out);
  return out.y;
}

}  // namespace aerotune
