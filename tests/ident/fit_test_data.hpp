// Measured responses made from a fit model for the fit tests, through the
// lti evaluator (not the fit's own response code) and e^{-jw tau}.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/ident/cifer_cost.hpp"
#include "aerotune/ident/fit_model.hpp"
#include "aerotune/ident/frequency_response_estimate.hpp"
#include "aerotune/ident/model_frequency_response.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune::testing {

inline std::vector<double> log_grid_hz(double from, double to, int points) {
  std::vector<double> hz(points);
  for (int k = 0; k < points; ++k) hz[k] = from * std::pow(to / from, k / (points - 1.0));
  return hz;
}

// The model's exact response on `hz` for each (input, output) pair, at
// the given coherence everywhere.
inline std::vector<MeasuredResponse> exact_responses(const FitModel& model, const Eigen::VectorXd& values,
                                                     const std::vector<std::pair<std::string, std::string>>& pairs,
                                                     const std::vector<double>& hz, double coherence = 1.0) {
  const ModelMatrices m = model.matrices(values);
  const FrequencyResponseEvaluator lti(StateSpace(m.a, m.b, m.c, m.d));
  std::vector<MeasuredResponse> out;
  for (const auto& [input, output] : pairs) {
    const int i = model.input_index(input);
    const int o = model.output_index(output);
    std::vector<std::complex<double>> h;
    for (double f : hz) {
      const double w = kTwoPi * f;
      h.push_back(lti.at_rad_s(w)(o, i) * std::polar(1.0, -w * model.delay(values, i)));
    }
    MeasuredResponse r;
    r.input = input;
    r.output = output;
    r.hz = hz;
    r.phase_deg = unwrapped_phase_deg(h);
    for (const auto& v : h) r.mag_db.push_back(20.0 * std::log10(std::abs(v)));
    r.coherence.assign(hz.size(), coherence);
    out.push_back(r);
  }
  return out;
}

// Adds N(0, sigma_db^2) to every magnitude and N(0, sigma_db^2 / W_p) to
// every phase: residuals of one variance under the CIFER weights.
inline void add_noise(std::vector<MeasuredResponse>& data, double sigma_db, double phase_weight, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (auto& r : data) {
    for (std::size_t k = 0; k < r.hz.size(); ++k) {
      r.mag_db[k] += sigma_db * normal(rng);
      r.phase_deg[k] += sigma_db / std::sqrt(phase_weight) * normal(rng);
    }
  }
}

// dG/dv_k at w (rad/s) by central differences, step 1e-6 |v_k|.
inline Eigen::MatrixXcd response_central_difference(const FitModel& model, const Eigen::VectorXd& v, int k,
                                                    double w) {
  ModelFrequencyResponseEvaluator plain(model, {});
  ModelFrequencyResponse plus, minus;
  const double h = 1e-6 * std::abs(v[k]);
  Eigen::VectorXd vp = v, vm = v;
  vp[k] += h;
  vm[k] -= h;
  plain.set_values(vp);
  plain.at_rad_s(w, plus, false);
  plain.set_values(vm);
  plain.at_rad_s(w, minus, false);
  return (plus.g - minus.g) / (2.0 * h);
}

}  // namespace aerotune::testing
