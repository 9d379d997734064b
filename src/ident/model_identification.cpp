#include "aerotune/ident/model_identification.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

void take_accuracy(const ParameterAccuracy& accuracy, const std::vector<int>& indices,
                   IdentificationResult& out) {
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const ParameterAccuracyEntry& e = accuracy.parameters[i];
    IdentifiedParameter& p = out.parameters[static_cast<std::size_t>(indices[i])];
    p.fitted = true;
    p.cramer_rao = e.cramer_rao;
    p.insensitivity = e.insensitivity;
    p.meets_guides = e.meets_guides;
  }
  for (const CorrelatedPair& c : accuracy.correlated) {
    // The offsets' names hold ':'; the parameters' never do.
    if (c.first.find(':') == std::string::npos && c.second.find(':') == std::string::npos) {
      out.correlated.push_back(c);
    }
  }
  out.notes.insert(out.notes.end(), accuracy.notes.begin(), accuracy.notes.end());
}

}  // namespace

IdentificationResult identify_model(const FitModel& model, const std::vector<MeasuredResponse>& data,
                                    const TimeRecords* records, const IdentificationOptions& options) {
  IdentificationResult out;
  for (const FitParameter& p : model.parameters) {
    IdentifiedParameter q;
    q.name = p.name;
    q.value = p.value;
    q.free = p.free;
    q.time_stage = p.free && p.time_stage;
    out.parameters.push_back(q);
  }
  // Stage 1: the time-stage parameters held at their start.
  FitModel frequency_model = model;
  std::vector<int> time_parameters;
  for (int k = 0; k < model.num_parameters(); ++k) {
    if (out.parameters[static_cast<std::size_t>(k)].time_stage) {
      frequency_model.parameters[static_cast<std::size_t>(k)].free = false;
      time_parameters.push_back(k);
    }
  }
  out.frequency = fit_frequency_responses(frequency_model, data, options.frequency);
  out.values = out.frequency.values;
  take_accuracy(out.frequency.accuracy, out.frequency.free_parameters, out);
  out.notes.push_back("frequency fit: " + out.frequency.summary.message);

  const bool have_records = records != nullptr && !records->records.empty();
  if (have_records) {
    FitModel time_model = model;
    for (int k = 0; k < model.num_parameters(); ++k) {
      FitParameter& p = time_model.parameters[static_cast<std::size_t>(k)];
      p.value = out.values[k];
      p.free = out.parameters[static_cast<std::size_t>(k)].time_stage;
    }
    out.time = fit_output_error(time_model, time_parameters, *records, options.time);
    out.values = out.time->values;
    // Its accuracy lists the fitted parameters first, then the offsets.
    ParameterAccuracy parameters_only = out.time->accuracy;
    parameters_only.parameters.resize(time_parameters.size());
    take_accuracy(parameters_only, time_parameters, out);
    out.notes.push_back("time-domain fit: " + out.time->summary.message);
  } else if (!time_parameters.empty()) {
    std::vector<std::string> names;
    for (int k : time_parameters) names.push_back(model.parameters[static_cast<std::size_t>(k)].name);
    out.notes.push_back(fmt::format("no records: the time-stage parameters {} are held at their start values",
                                    fmt::join(names, ", ")));
  }
  for (std::size_t k = 0; k < out.parameters.size(); ++k) out.parameters[k].value = out.values[static_cast<Eigen::Index>(k)];
  std::stable_sort(out.correlated.begin(), out.correlated.end(), [](const CorrelatedPair& a, const CorrelatedPair& b) {
    return std::abs(a.correlation) > std::abs(b.correlation);
  });
  return out;
}

ParametricStateSpace identified_parametric_model(const ParametricStateSpace& structure,
                                                 const IdentificationResult& result,
                                                 const std::vector<InputDelay>& delays,
                                                 std::vector<std::string>* notes) {
  if (result.values.size() != structure.num_parameters() ||
      result.parameters.size() != static_cast<std::size_t>(structure.num_parameters())) {
    throw InputError(fmt::format("identified model: {} values for {} parameters", result.values.size(),
                                 structure.num_parameters()));
  }
  std::vector<ModelParameter> parameters = structure.parameters();
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    ModelParameter& p = parameters[k];
    const IdentifiedParameter& q = result.parameters[k];
    p.value = result.values[static_cast<Eigen::Index>(k)];
    if (!q.fitted) continue;
    if (std::isfinite(q.cramer_rao) && q.cramer_rao > 0.0) {
      ParameterUncertainty u;
      u.kind = UncertaintyKind::kNormal;
      u.sd = q.cramer_rao;
      u.lower = std::max(p.lower, p.value - u.box_sigmas * u.sd);
      u.upper = std::min(p.upper, p.value + u.box_sigmas * u.sd);
      p.uncertainty = u;
    } else {
      p.uncertainty = ParameterUncertainty{};  // no bound from the data: no stated spread
    }
  }
  ParametricStateSpace identified(std::move(parameters), structure.nominal(), structure.entries());
  std::vector<InputDelay> kept;
  for (const InputDelay& d : delays) {
    if (identified.values()[d.parameter] > 0.0) {
      kept.push_back(d);
    } else if (notes) {
      notes->push_back(fmt::format("the delay of input '{}' ({}) is 0: no Pade states for it",
                                   structure.nominal().inputs()[static_cast<std::size_t>(d.input)].name,
                                   structure.parameters()[static_cast<std::size_t>(d.parameter)].name));
    }
  }
  return with_pade_input_delays(identified, kept);
}

}  // namespace aerotune
