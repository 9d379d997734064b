// The shipped R-50 fit structure (models/r50-hover.structure.yaml) and
// the truth it is fitted to in the tests and bench_fit: the published
// derivatives of models/r50-hover.yaml, a delay of `delay_s` on every input.
#pragma once

#include <string>
#include <vector>

#include "aerotune/ident/parametric_fit_model.hpp"
#include "aerotune/io/fit_structure.hpp"
#include "aerotune/io/model_file.hpp"
#include "ident/fit_test_data.hpp"

namespace aerotune::testing {

inline std::string r50_source_path(const std::string& relative) {
  return std::string(AEROTUNE_SOURCE_DIR) + "/" + relative;
}

inline const FitStructure& r50_structure() {
  static const FitStructure s = load_fit_structure(r50_source_path("models/r50-hover.structure.yaml"));
  return s;
}

// models/r50-hover-on-axis.structure.yaml: the on-axis pairs, the
// derivatives a sweep per axis does not excite held.
inline const FitStructure& r50_on_axis_structure() {
  static const FitStructure s = load_fit_structure(r50_source_path("models/r50-hover-on-axis.structure.yaml"));
  return s;
}

inline FitModel r50_fit_model(const FitStructure& s = r50_structure()) {
  return parametric_fit_model(*s.model.parametric, s.input_delays());
}

// Every structure parameter at its published value (the delays at delay_s).
inline Eigen::VectorXd r50_published_values(double delay_s = 0.01) {
  const FitStructure& s = r50_structure();
  const Model published = load_model_file(r50_source_path("models/r50-hover.yaml"));
  const ParametricStateSpace& p = *s.model.parametric;
  Eigen::VectorXd v = p.values();
  for (int k = 0; k < p.num_parameters(); ++k) {
    const std::string& name = p.parameters()[static_cast<std::size_t>(k)].name;
    const std::vector<std::string> names = published.parametric->parameter_names();
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      v[k] = published.parametric->values()[published.parametric->parameter_index(name)];
    } else {
      v[k] = delay_s;  // a delay
    }
  }
  return v;
}

// The exact responses of every pair of the structure at `values`, `points`
// log-spaced over its band, at one coherence.
inline std::vector<MeasuredResponse> r50_exact_data(const Eigen::VectorXd& values, int points = 100,
                                                    double coherence = 0.9) {
  const FitModel model = r50_fit_model();
  std::vector<MeasuredResponse> out;
  for (const FitPair& p : r50_structure().pairs) {
    MeasuredResponse r = exact_responses(model, values, {{p.input, p.output}},
                                         log_grid_hz(p.from_hz, p.to_hz, points), coherence)[0];
    r.from_hz = p.from_hz;
    r.to_hz = p.to_hz;
    out.push_back(r);
  }
  return out;
}

}  // namespace aerotune::testing
