// The frequency-response cost of a fit model against measured responses
// (CIFER's, Tischler & Remple; docs/identification.md, sec. 4.1). Per
// input-output pair p with n_p frequencies:
//
//   J_p = 20/n_p sum_k W_gamma,k [ W_g (|T_data|_dB - |T_model|_dB)^2
//                                + W_p (angle T_data - angle T_model)_deg^2 ]
//   W_gamma = [1.58 (1 - exp(-gamma^2))]^2,   J = mean over the pairs of J_p,
//
// the phase difference wrapped into [-180, 180] deg (the data's phase is
// unwrapped along its grid, the model's is not: only the difference is
// defined). Residuals are chosen so that sum r^2 = J:
//   r = sqrt(20 W_gamma W_g / (n_p P)) (|T_model|_dB - |T_data|_dB), and the
//   same with W_p for the phase, P pairs; two per frequency, pair by pair.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "aerotune/ident/fit_model.hpp"
#include "aerotune/ident/model_frequency_response.hpp"

namespace aerotune {

// One input-output pair's measured response (an `aerotune frf` CSV:
// hz, mag_db, phase_deg, coherence) and the range fitted.
struct MeasuredResponse {
  std::string input, output;  // the model's channel names
  std::vector<double> hz, mag_db, phase_deg, coherence;
  // The frequencies fitted (Hz, inclusive); points outside, or with a
  // non-finite magnitude, phase or coherence, are left out.
  double from_hz = 0.0;
  double to_hz = std::numeric_limits<double>::infinity();
};

struct CiferWeights {
  double magnitude = 1.0;    // W_g, per dB^2
  double phase = 0.01745;    // W_p, per deg^2 (1 dB ~ 7.57 deg)
  double scale = 20.0;       // the 20 of 20/n_p: J ~ 100 for a good fit

  void validate() const;  // InputError naming the first bad field
};

// W_gamma = [1.58 (1 - exp(-gamma^2))]^2 for gamma^2 = coherence.
double coherence_weight(double coherence);

struct CiferPair {
  std::string input, output;
  int input_index = 0, output_index = 0;
  int points = 0;       // n_p, the frequencies fitted
  int first_residual = 0;  // its residuals are [first, first + 2 points)
};

class CiferCost {
 public:
  // Throws InputError for a pair naming an unknown channel (did-you-mean),
  // a pair given twice, columns of different lengths, a coherence outside
  // [0, 1], or a pair with no point to fit.
  CiferCost(const FitModel& model, const std::vector<MeasuredResponse>& data, const CiferWeights& weights = {});

  int num_residuals() const { return num_residuals_; }
  const std::vector<CiferPair>& pairs() const { return pairs_; }
  const std::vector<int>& free_parameters() const { return evaluator_.parameters(); }

  // r at `values` (every parameter) and, when jacobian is not null,
  // dr/dp over the free parameters (num_residuals x free). False where the
  // model's response is not finite or zero at a fitted frequency.
  bool evaluate(const Eigen::VectorXd& values, Eigen::VectorXd& residuals, Eigen::MatrixXd* jacobian);
  // J_p per pair from the residuals.
  std::vector<double> pair_costs(const Eigen::VectorXd& residuals) const;

 private:
  struct Point {
    int pair = 0;
    int residual = 0;
    double mag_db = 0.0, phase_deg = 0.0;
    double magnitude_scale = 0.0, phase_scale = 0.0;  // sqrt of each term's weight
  };
  std::vector<CiferPair> pairs_;
  std::vector<double> frequencies_rad_s_;      // distinct, ascending
  std::vector<std::vector<Point>> points_at_;  // per distinct frequency
  int num_residuals_ = 0;
  ModelFrequencyResponseEvaluator evaluator_;
  ModelFrequencyResponse response_;
};

}  // namespace aerotune
