// A fit model flown with a flight record's inputs (docs/identification.md,
// sec. 4.4): from rest (x(0) = 0, the record taken about trim), each input
// delayed by its tau_j (linear interpolation between samples, the first
// sample held before the record starts) plus a bias, held first-order
// (linear) between samples and integrated exactly
//
//   x[k+1] = Phi x[k] + G1 u[k] + G2 (u[k+1] - u[k]) / T,
//   exp([[A, B, 0], [0, 0, I], [0, 0, 0]] T) = [[Phi, G1, G2], [0, I, T I], [0, 0, I]],
//
// and each output shifted by a reference shift: y = C x + D u + shift.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "aerotune/ident/fit_model.hpp"

namespace aerotune {

struct TimeRecord {
  std::string name;          // for messages, e.g. its file
  double sample_time = 0.0;  // s, > 0
  Eigen::MatrixXd inputs;    // samples x the model's inputs, in its order
  Eigen::MatrixXd outputs;   // samples x the measured outputs (TimeRecords::outputs)
};

struct TimeRecords {
  std::vector<std::string> outputs;  // the measured outputs: model output names
  std::vector<TimeRecord> records;
};

// Per record: a constant added to every input (the model's order) and to
// every measured output. Empty vectors stand for zeros.
struct RecordOffsets {
  Eigen::VectorXd input_bias;
  Eigen::VectorXd output_shift;
};

// The simulated measured outputs (samples x records.outputs) of one record.
// Throws InputError for sizes that disagree or an unknown output name.
Eigen::MatrixXd simulate_record(const FitModel& model, const Eigen::VectorXd& values, const TimeRecord& record,
                                const std::vector<std::string>& outputs, const RecordOffsets& offsets = {});

}  // namespace aerotune
