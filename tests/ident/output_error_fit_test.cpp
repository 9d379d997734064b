#include "aerotune/ident/output_error_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "aerotune/core/error.hpp"
#include "aerotune/ident/record_simulation.hpp"
#include "aerotune/ident/time_domain_match.hpp"
#include "ident/record_simulator.hpp"
#include "ident/term_model.hpp"

namespace aerotune {
namespace {

using testing::fit_model;
using testing::roll_yaw_model;

// x' = -a x + b u, y = x (parameters a, b), optionally delayed by tau.
FitModel first_order_model(double a, double b, double tau) {
  testing::TermModel t;
  t.states = 1;
  t.inputs = {"u"};
  t.outputs = {"y"};
  t.parameters = {{"a", a}, {"b", b}, {"tau", tau}};
  t.terms = {{'A', 0, 0, -1.0, 0, -1}, {'B', 0, 0, 1.0, 1, -1}, {'C', 0, 0, 1.0, -1, -1}};
  t.input_delays = {2};
  return fit_model(t);
}

TEST(RecordSimulation, IsTheClosedFormOfARampDelayedBiasedAndShifted) {
  // u = t from 0, delayed by 3 samples, plus a bias c: y(t) = (b/a) (s - (1 - e^{-a s})/a)
  // with s = t - tau for t >= tau (0 before), plus (b c / a)(1 - e^{-a t}), plus the shift.
  const double a = 2.0, b = 3.0, dt = 0.01, tau = 0.03, c = 0.2, shift = -0.5;
  const FitModel model = first_order_model(a, b, tau);
  TimeRecord rec;
  rec.name = "ramp";
  rec.sample_time = dt;
  rec.inputs.resize(300, 1);
  for (int k = 0; k < 300; ++k) rec.inputs(k, 0) = k * dt;
  RecordOffsets offsets{Eigen::VectorXd::Constant(1, c), Eigen::VectorXd::Constant(1, shift)};
  const Eigen::MatrixXd y = simulate_record(model, model.values(), rec, {"y"}, offsets);
  for (int k = 0; k < 300; ++k) {
    const double t = k * dt;
    const double s = std::max(0.0, t - tau);
    const double expected = b / a * (s - (1.0 - std::exp(-a * s)) / a) + b * c / a * (1.0 - std::exp(-a * t)) + shift;
    EXPECT_NEAR(y(k, 0), expected, 1e-13) << t;
  }
}

TEST(TimeDomainMatch, TheilAndRmsAreTheirClosedForms) {
  Eigen::VectorXd y(200);
  for (int k = 0; k < 200; ++k) y[k] = std::sin(0.1 * k) + 0.3;
  const double rms_y = std::sqrt(y.squaredNorm() / 200.0);
  EXPECT_NEAR(theil_inequality_coefficient(y, 0.9 * y), 0.1 / 1.9, 1e-15);
  EXPECT_NEAR(rms_error(y, 0.9 * y), 0.1 * rms_y, 1e-15);
  EXPECT_NEAR(theil_inequality_coefficient(y, -y), 1.0, 1e-15);
  EXPECT_NEAR(theil_inequality_coefficient(y, Eigen::VectorXd::Zero(200)), 1.0, 1e-15);
  EXPECT_EQ(theil_inequality_coefficient(y, y), 0.0);
  EXPECT_TRUE(std::isnan(theil_inequality_coefficient(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3))));
  // A constant offset e on a zero-mean y with rms s: TIC = |e| / (s + sqrt(s^2 + e^2)).
  Eigen::VectorXd z(100);
  for (int k = 0; k < 100; ++k) z[k] = k % 2 == 0 ? 1.0 : -1.0;
  EXPECT_NEAR(theil_inequality_coefficient(z, z.array() + 0.5), 0.5 / (1.0 + std::sqrt(1.25)), 1e-15);
  EXPECT_THROW(rms_error(y, z), InputError);

  const TimeDomainMatch m = time_domain_match({"p"}, {y.head(100), y.tail(100)}, {0.9 * y.head(100), 0.9 * y.tail(100)});
  ASSERT_EQ(m.outputs.size(), 1u);
  EXPECT_NEAR(m.outputs[0].tic, 0.1 / 1.9, 1e-15);
  EXPECT_NEAR(m.outputs[0].rms, 0.1 * rms_y, 1e-15);
  ASSERT_EQ(m.records.size(), 2u);
  EXPECT_NEAR(m.records[1][0].tic, 0.1 / 1.9, 1e-15);
}

// A 3-2-1-1 of amplitude `amp` on input j, starting at 0.5 s, pulses of dt_s.
TimeRecord doublet_record(const std::string& name, int input, double amp, double pulse_s, int samples,
                          const FitModel& truth, const RecordOffsets& offsets) {
  TimeRecord r;
  r.name = name;
  r.sample_time = 0.01;
  r.inputs = Eigen::MatrixXd::Zero(samples, 2);
  const int widths[] = {3, 2, 1, 1};
  int at = 50;
  double sign = 1.0;
  for (int w : widths) {
    const int n = static_cast<int>(std::lround(w * pulse_s / r.sample_time));
    for (int k = at; k < at + n && k < samples; ++k) r.inputs(k, input) = sign * amp;
    at += n;
    sign = -sign;
  }
  // The records as flown: inputs about a trim the biases take out.
  r.inputs.col(1 - input).setConstant(0.05 * (input + 1));
  r.outputs = simulate_record(truth, truth.values(), r, {"p", "r"}, offsets);
  return r;
}

TimeRecords roll_yaw_records(const FitModel& truth) {
  TimeRecords recs;
  recs.outputs = {"p", "r"};
  const RecordOffsets o1{Eigen::Vector2d(0.01, -0.05), Eigen::Vector2d(0.02, -0.01)};
  const RecordOffsets o2{Eigen::Vector2d(-0.02, -0.1), Eigen::Vector2d(-0.03, 0.015)};
  recs.records.push_back(doublet_record("lat", 0, 0.05, 0.2, 300, truth, o1));
  recs.records.push_back(doublet_record("ped", 1, 0.04, 0.3, 350, truth, o2));
  return recs;
}

TEST(RecordSimulator, DerivativesMatchCentralDifferences) {
  const FitModel model = fit_model(roll_yaw_model());
  const TimeRecords recs = roll_yaw_records(model);
  const std::vector<int> params = {0, 1, 2, 3, 4, 5};  // all but the delay
  const RecordSimulator sim(model, {0, 1}, params);
  const RecordSimulator plain(model, {0, 1}, {});
  const RecordOffsets offsets{Eigen::Vector2d(0.01, 0.02), Eigen::Vector2d(0.0, 0.0)};
  RecordResponse out, plus, minus;
  const Eigen::VectorXd v = model.values();
  sim.simulate(v, recs.records[0], offsets, true, out);
  for (std::size_t i = 0; i < params.size(); ++i) {
    const int k = params[i];
    const double h = 1e-6 * std::abs(v[k]);
    Eigen::VectorXd vp = v, vm = v;
    vp[k] += h;
    vm[k] -= h;
    plain.simulate(vp, recs.records[0], offsets, false, plus);
    plain.simulate(vm, recs.records[0], offsets, false, minus);
    const Eigen::MatrixXd fd = (plus.y - minus.y) / (2.0 * h);
    EXPECT_LT((out.dy[i] - fd).norm(), 1e-6 * fd.norm() + 1e-12) << model.parameters[k].name;
  }
  for (int j = 0; j < 2; ++j) {
    RecordOffsets op = offsets, om = offsets;
    op.input_bias[j] += 1e-6;
    om.input_bias[j] -= 1e-6;
    plain.simulate(v, recs.records[0], op, false, plus);
    plain.simulate(v, recs.records[0], om, false, minus);
    const Eigen::MatrixXd fd = (plus.y - minus.y) / 2e-6;
    EXPECT_LT((out.dy_dbias[j] - fd).norm(), 1e-7 * fd.norm()) << j;
  }
}

TEST(OutputErrorFit, RecoversCouplingsBiasesAndShiftsFromExactRecords) {
  const FitModel truth = fit_model(roll_yaw_model());
  const TimeRecords recs = roll_yaw_records(truth);
  FitModel model = truth;
  model.parameters[3].value = -2.0;  // Np, truly -3.5
  model.parameters[5].value = 25.0;  // Nped, truly 33
  const OutputErrorResult fit = fit_output_error(model, {3, 5}, recs);
  EXPECT_EQ(fit.summary.termination, FitTermination::kConverged) << fit.summary.message;
  EXPECT_NEAR(fit.values[3], -3.5, 1e-8 * 3.5);
  EXPECT_NEAR(fit.values[5], 33.0, 1e-8 * 33.0);
  EXPECT_EQ(fit.values[0], truth.parameters[0].value);  // held
  EXPECT_NEAR(fit.offsets[0].input_bias[0], 0.01, 1e-9);
  EXPECT_NEAR(fit.offsets[1].input_bias[1], -0.1, 1e-9);
  EXPECT_NEAR(fit.offsets[1].output_shift[0], -0.03, 1e-9);
  EXPECT_LT(fit.cost, 1e-16);
  ASSERT_EQ(fit.match.outputs.size(), 2u);
  EXPECT_LT(fit.match.outputs[0].tic, 1e-6);
  EXPECT_EQ(fit.accuracy.parameters.size(), 2u + 2u * 4u);
  EXPECT_EQ(fit.accuracy.parameters[2].name, "lat:dlat.bias");
  EXPECT_EQ(fit.accuracy.parameters[5].name, "lat:r.shift");
}

TEST(OutputErrorFit, VerificationFitsOnlyTheOffsetsAndReportsTheMatch) {
  // A model whose Nped is 10 % low, verified on records of the true one:
  // the offsets cannot make up the gain, the match says so.
  const FitModel truth = fit_model(roll_yaw_model());
  const TimeRecords recs = roll_yaw_records(truth);
  FitModel model = truth;
  model.parameters[5].value = 0.9 * 33.0;
  const OutputErrorResult check = fit_output_error(model, {}, recs);
  EXPECT_EQ(check.values[5], 0.9 * 33.0);
  EXPECT_GT(check.match.outputs[1].tic, 1e-3);
  EXPECT_LT(check.match.outputs[1].tic, 0.1);
  // The reported figures are those of the reported simulation.
  const Eigen::MatrixXd y = simulate_record(model, check.values, recs.records[1], {"p", "r"}, check.offsets[1]);
  EXPECT_NEAR(check.match.records[1][1].rms, rms_error(recs.records[1].outputs.col(1), y.col(1)), 1e-15);
}

TEST(OutputErrorFit, BadRequestsAreInputErrors) {
  const FitModel model = fit_model(roll_yaw_model());
  TimeRecords recs = roll_yaw_records(model);
  auto message = [&](const std::vector<int>& params, const TimeRecords& r) {
    try {
      fit_output_error(model, params, r);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  EXPECT_NE(message({6}, recs).find("'tau_ped' is the delay of input 'dped'"), std::string::npos) << message({6}, recs);
  TimeRecords bad = recs;
  bad.outputs = {"p", "rr"};
  EXPECT_NE(message({3}, bad).find("unknown output 'rr' (did you mean 'r'?)"), std::string::npos) << message({3}, bad);
  bad = recs;
  bad.records[1].inputs.conservativeResize(Eigen::NoChange, 1);
  EXPECT_NE(message({3}, bad).find("record 'ped': 1 input columns for the model's 2 inputs"), std::string::npos)
      << message({3}, bad);
  bad = recs;
  bad.records[0].outputs.conservativeResize(10, Eigen::NoChange);
  EXPECT_NE(message({3}, bad).find("record 'lat': outputs are 10 x 2, expected 300 x 2"), std::string::npos)
      << message({3}, bad);
  EXPECT_NE(message({3, 3}, recs).find("given twice"), std::string::npos);
}

}  // namespace
}  // namespace aerotune
