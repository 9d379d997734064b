#include "aerotune/ident/output_error_fit.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <set>

#include "aerotune/core/error.hpp"
#include "levenberg_marquardt.hpp"
#include "record_simulator.hpp"

namespace aerotune {

void OutputErrorOptions::validate() const {
  accuracy.validate();
  for (double w : output_weights) {
    if (!(w >= 0.0) || !std::isfinite(w)) throw InputError(fmt::format("output_weights: {} is not a number >= 0", w));
  }
  solver.validate();
}

OutputErrorResult fit_output_error(const FitModel& model, const std::vector<int>& parameters, const TimeRecords& records,
                                   const OutputErrorOptions& options) {
  options.validate();
  model.validate();
  if (records.records.empty()) throw InputError("time-domain fit: no record");
  if (records.outputs.empty()) throw InputError("time-domain fit: no measured output");
  std::vector<int> outputs;
  for (const auto& name : records.outputs) {
    try {
      outputs.push_back(model.output_index(name));
    } catch (const InputError& e) {
      throw InputError(fmt::format("time-domain fit: measured {}", e.what()));
    }
  }
  std::set<int> seen;
  for (int k : parameters) {
    if (k < 0 || k >= model.num_parameters()) {
      throw InputError(fmt::format("time-domain fit: no parameter {} ({} parameters)", k, model.num_parameters()));
    }
    if (!model.parameters[k].free) {
      throw InputError(fmt::format("time-domain fit: parameter '{}' is fixed", model.parameters[k].name));
    }
    if (!seen.insert(k).second) {
      throw InputError(fmt::format("time-domain fit: parameter '{}' given twice", model.parameters[k].name));
    }
  }
  const auto ny = static_cast<Eigen::Index>(outputs.size());
  const auto nu = static_cast<Eigen::Index>(model.inputs.size());
  if (!options.output_weights.empty() && static_cast<Eigen::Index>(options.output_weights.size()) != ny) {
    throw InputError(fmt::format("output_weights: {} weights for {} measured outputs", options.output_weights.size(), ny));
  }
  const RecordSimulator simulator(model, outputs, parameters);

  // Sizes first (through the simulator's checks), then the weights.
  Eigen::Index samples = 0;
  Eigen::VectorXd mean_square = Eigen::VectorXd::Zero(ny);
  for (const TimeRecord& r : records.records) {
    if (r.outputs.rows() != r.inputs.rows() || r.outputs.cols() != ny) {
      throw InputError(fmt::format("record '{}': outputs are {} x {}, expected {} x {}", r.name, r.outputs.rows(),
                                   r.outputs.cols(), r.inputs.rows(), ny));
    }
    samples += r.outputs.rows();
    mean_square += r.outputs.colwise().squaredNorm().transpose();
  }
  mean_square /= static_cast<double>(samples);
  std::vector<double> weights = options.output_weights;
  if (weights.empty()) {
    for (Eigen::Index o = 0; o < ny; ++o) weights.push_back(mean_square[o] > 0.0 ? 1.0 / mean_square[o] : 1.0);
  }
  Eigen::VectorXd scale(ny);
  for (Eigen::Index o = 0; o < ny; ++o) scale[o] = std::sqrt(weights[o] / static_cast<double>(samples));

  // Unknowns: the parameters, then per record its biases and shifts.
  const auto np = static_cast<Eigen::Index>(parameters.size());
  const Eigen::Index per_record = (options.fit_input_bias ? nu : 0) + (options.fit_output_shift ? ny : 0);
  const auto records_count = static_cast<Eigen::Index>(records.records.size());
  const Eigen::Index unknowns = np + per_record * records_count;
  const Eigen::Index residuals = samples * ny;

  Eigen::VectorXd values = model.values();
  auto unpack = [&](const Eigen::VectorXd& x, Eigen::VectorXd& full, std::vector<RecordOffsets>& offsets) {
    for (Eigen::Index i = 0; i < np; ++i) full[parameters[i]] = x[i];
    offsets.assign(records.records.size(), {Eigen::VectorXd::Zero(nu), Eigen::VectorXd::Zero(ny)});
    for (Eigen::Index r = 0; r < records_count; ++r) {
      Eigen::Index at = np + r * per_record;
      if (options.fit_input_bias) {
        offsets[r].input_bias = x.segment(at, nu);
        at += nu;
      }
      if (options.fit_output_shift) offsets[r].output_shift = x.segment(at, ny);
    }
  };

  Eigen::VectorXd full = values;
  std::vector<RecordOffsets> offsets;
  RecordResponse response;
  auto evaluate = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* jacobian) {
    unpack(x, full, offsets);
    r.resize(residuals);
    if (jacobian != nullptr) jacobian->setZero(residuals, unknowns);
    Eigen::Index row = 0;
    for (Eigen::Index rec = 0; rec < records_count; ++rec) {
      const TimeRecord& record = records.records[rec];
      try {
        simulator.simulate(full, record, offsets[rec], jacobian != nullptr, response);
      } catch (const NumericalError&) {
        return false;
      }
      const Eigen::Index n = record.outputs.rows();
      // Residuals sample-major: row + k * ny + o.
      for (Eigen::Index k = 0; k < n; ++k) {
        for (Eigen::Index o = 0; o < ny; ++o) {
          const Eigen::Index i = row + k * ny + o;
          r[i] = scale[o] * (response.y(k, o) - record.outputs(k, o));
          if (jacobian == nullptr) continue;
          for (Eigen::Index p = 0; p < np; ++p) (*jacobian)(i, p) = scale[o] * response.dy[p](k, o);
          Eigen::Index at = np + rec * per_record;
          if (options.fit_input_bias) {
            for (Eigen::Index j = 0; j < nu; ++j) (*jacobian)(i, at + j) = scale[o] * response.dy_dbias[j](k, o);
            at += nu;
          }
          if (options.fit_output_shift) (*jacobian)(i, at + o) = scale[o];
        }
      }
      row += n * ny;
    }
    return true;
  };

  LeastSquaresProblem problem;
  problem.num_residuals = static_cast<int>(residuals);
  problem.evaluate = evaluate;
  problem.lower = Eigen::VectorXd::Constant(unknowns, -std::numeric_limits<double>::infinity());
  problem.upper = Eigen::VectorXd::Constant(unknowns, std::numeric_limits<double>::infinity());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(unknowns);
  for (Eigen::Index i = 0; i < np; ++i) {
    x[i] = values[parameters[i]];
    problem.lower[i] = model.parameters[parameters[i]].lower;
    problem.upper[i] = model.parameters[parameters[i]].upper;
  }

  OutputErrorResult result;
  result.summary = solve_least_squares(problem, x, options.solver);
  Eigen::VectorXd r;
  Eigen::MatrixXd jacobian;
  if (!evaluate(x, r, &jacobian)) throw NumericalError("time-domain fit: a simulation diverged at the solution");
  result.values = full;
  result.offsets = offsets;
  result.fitted_parameters = parameters;
  result.output_weights = weights;
  result.cost = r.squaredNorm();

  std::vector<std::string> names;
  for (int k : parameters) names.push_back(model.parameters[k].name);
  for (std::size_t rec = 0; rec < records.records.size(); ++rec) {
    const std::string& given = records.records[rec].name;
    const std::string record = given.empty() ? fmt::format("record{}", rec + 1) : given;
    if (options.fit_input_bias) {
      for (const auto& in : model.inputs) names.push_back(fmt::format("{}:{}.bias", record, in));
    }
    if (options.fit_output_shift) {
      for (const auto& out : records.outputs) names.push_back(fmt::format("{}:{}.shift", record, out));
    }
  }
  result.accuracy = parameter_accuracy(jacobian, r, names, x, options.accuracy);

  std::vector<Eigen::MatrixXd> measured;
  for (Eigen::Index rec = 0; rec < records_count; ++rec) {
    simulator.simulate(full, records.records[rec], offsets[rec], false, response);
    result.simulated.push_back(response.y);
    measured.push_back(records.records[rec].outputs);
  }
  result.match = time_domain_match(records.outputs, measured, result.simulated);
  return result;
}

}  // namespace aerotune
