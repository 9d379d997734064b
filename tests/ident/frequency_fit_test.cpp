#include "aerotune/ident/frequency_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/ident/cifer_cost.hpp"
#include "aerotune/ident/model_frequency_response.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "ident/fit_test_data.hpp"
#include "ident/term_model.hpp"

namespace aerotune {
namespace {

using testing::exact_responses;
using testing::fit_model;
using testing::log_grid_hz;
using testing::roll_yaw_model;

const std::vector<std::pair<std::string, std::string>> kPairs = {{"dlat", "p"}, {"dped", "r"}, {"dlat", "r"}};

std::vector<MeasuredResponse> roll_yaw_data(const FitModel& model, int points = 60, double coherence = 1.0) {
  return exact_responses(model, model.values(), kPairs, log_grid_hz(0.2, 15.0, points), coherence);
}

// Every parameter moved by +-(15 .. 35) %.
Eigen::VectorXd perturbed(const Eigen::VectorXd& v) {
  Eigen::VectorXd p = v;
  for (Eigen::Index k = 0; k < v.size(); ++k) p[k] *= 1.0 + (k % 2 == 0 ? 1.0 : -1.0) * (0.15 + 0.2 * k / v.size());
  return p;
}

void set_values(FitModel& model, const Eigen::VectorXd& v) {
  for (int k = 0; k < model.num_parameters(); ++k) model.parameters[k].value = v[k];
}

TEST(ModelFrequencyResponse, AgreesWithTheLtiEvaluatorTimesTheDelay) {
  const FitModel model = fit_model(roll_yaw_model());
  const Eigen::VectorXd v = model.values();
  ModelFrequencyResponseEvaluator eval(model, model.free_parameters());
  eval.set_values(v);
  const ModelMatrices m = model.matrices(v);
  const FrequencyResponseEvaluator lti(StateSpace(m.a, m.b, m.c, m.d), FrequencyResponseEvaluator::Method::kHessenberg);
  ModelFrequencyResponse out;
  for (double w : {0.3, 4.0, 12.0, 60.0}) {
    ASSERT_TRUE(eval.at_rad_s(w, out));
    Eigen::MatrixXcd g = lti.at_rad_s(w);
    g.col(1) *= std::polar(1.0, -w * 0.02);
    EXPECT_LT((out.g - g).norm(), 1e-13 * g.norm()) << w;
  }
}

TEST(ModelFrequencyResponse, DerivativesMatchCentralDifferences) {
  const FitModel model = fit_model(roll_yaw_model());
  const Eigen::VectorXd v = model.values();
  ModelFrequencyResponseEvaluator eval(model, model.free_parameters());
  eval.set_values(v);
  ModelFrequencyResponse out;
  for (double w : {0.5, 8.0, 40.0}) {
    ASSERT_TRUE(eval.at_rad_s(w, out));
    for (int k = 0; k < model.num_parameters(); ++k) {
      const Eigen::MatrixXcd fd = testing::response_central_difference(model, v, k, w);
      EXPECT_LT((out.dg[k] - fd).norm(), 1e-6 * (fd.norm() + 1e-3 * out.g.norm()))
          << model.parameters[k].name << " at " << w << " rad/s";
    }
  }
}

TEST(CiferCost, IsTheClosedFormForAConstantOffset) {
  // Data 1 dB above and 2 deg ahead of the model at coherence 0.5: every
  // point contributes W_gamma (1 + 0.01745 * 4), so J_p = 20 W_gamma (1.0698).
  const FitModel model = fit_model(roll_yaw_model());
  std::vector<MeasuredResponse> data = roll_yaw_data(model, 40, 0.5);
  for (auto& r : data) {
    for (auto& m : r.mag_db) m += 1.0;
    for (auto& p : r.phase_deg) p += 2.0 + 720.0;  // and two turns, which the wrapping takes out
  }
  CiferCost cost(model, data);
  Eigen::VectorXd r;
  ASSERT_TRUE(cost.evaluate(model.values(), r, nullptr));
  const double w = std::pow(1.58 * (1.0 - std::exp(-0.5)), 2);
  EXPECT_NEAR(coherence_weight(0.5), w, 1e-15);
  const double expected = 20.0 * w * (1.0 + 0.01745 * 4.0);
  for (double j : cost.pair_costs(r)) EXPECT_NEAR(j, expected, 1e-9 * expected);
  EXPECT_NEAR(r.squaredNorm(), expected, 1e-9 * expected);  // the mean over pairs
}

TEST(CiferCost, JacobianMatchesCentralDifferences) {
  const FitModel model = fit_model(roll_yaw_model());
  const std::vector<MeasuredResponse> data = roll_yaw_data(model, 30, 0.7);
  FitModel start = model;
  set_values(start, perturbed(model.values()));
  CiferCost cost(start, data);
  const Eigen::VectorXd v = start.values();
  Eigen::VectorXd r, rp, rm;
  Eigen::MatrixXd jac;
  ASSERT_TRUE(cost.evaluate(v, r, &jac));
  ASSERT_EQ(jac.cols(), 7);
  for (int k = 0; k < 7; ++k) {
    const double h = 1e-6 * std::abs(v[k]);
    Eigen::VectorXd vp = v, vm = v;
    vp[k] += h;
    vm[k] -= h;
    ASSERT_TRUE(cost.evaluate(vp, rp, nullptr));
    ASSERT_TRUE(cost.evaluate(vm, rm, nullptr));
    const Eigen::VectorXd fd = (rp - rm) / (2.0 * h);
    EXPECT_LT((jac.col(k) - fd).norm(), 1e-6 * fd.norm() + 1e-9) << start.parameters[k].name;
  }
}

TEST(FrequencyFit, RecoversEveryFreeParameterFromExactResponses) {
  const FitModel truth = fit_model(roll_yaw_model());
  const std::vector<MeasuredResponse> data = roll_yaw_data(truth);
  FitModel model = truth;
  set_values(model, perturbed(truth.values()));
  model.parameters[4].free = false;  // Nr held at its true value
  model.parameters[4].value = truth.parameters[4].value;
  const FrequencyFitResult fit = fit_frequency_responses(model, data);
  EXPECT_EQ(fit.summary.termination, FitTermination::kConverged) << fit.summary.message;
  EXPECT_GT(fit.summary.initial_cost, 1.0);
  for (int k = 0; k < truth.num_parameters(); ++k) {
    EXPECT_NEAR(fit.values[k], truth.parameters[k].value, 1e-6 * std::abs(truth.parameters[k].value))
        << truth.parameters[k].name;
  }
  EXPECT_EQ(fit.free_parameters.size(), 6u);
  EXPECT_LT(fit.average_cost, 1e-12);
  ASSERT_EQ(fit.costs.size(), 3u);
  EXPECT_EQ(fit.costs[1].input, "dped");
  EXPECT_EQ(fit.costs[1].points, 60);
}

TEST(FrequencyFit, HonoursTheBounds) {
  const FitModel truth = fit_model(roll_yaw_model());
  const std::vector<MeasuredResponse> data = roll_yaw_data(truth);
  FitModel model = truth;
  set_values(model, perturbed(truth.values()));
  model.parameters[0].upper = 150.0;  // Lb, truly 160
  model.parameters[0].value = 140.0;
  const FrequencyFitResult fit = fit_frequency_responses(model, data);
  EXPECT_LE(fit.values[0], 150.0);
  EXPECT_NEAR(fit.values[0], 150.0, 1e-9);
  EXPECT_GT(fit.average_cost, 1e-3);  // the truth is out of reach
}

TEST(FrequencyFit, SpreadOverNoiseSeedsMatchesTheCramerRaoBounds) {
  const FitModel truth = fit_model(roll_yaw_model());
  const std::vector<MeasuredResponse> exact = roll_yaw_data(truth, 50);
  const int seeds = 40;
  const int m = truth.num_parameters();
  Eigen::MatrixXd fitted(seeds, m);
  Eigen::VectorXd bound_sum = Eigen::VectorXd::Zero(m);
  for (int s = 0; s < seeds; ++s) {
    std::vector<MeasuredResponse> data = exact;
    testing::add_noise(data, 0.4, 0.01745, 1000 + s);
    const FrequencyFitResult fit = fit_frequency_responses(truth, data);
    ASSERT_NE(fit.summary.termination, FitTermination::kMaxIterations);
    fitted.row(s) = fit.values.transpose();
    for (int k = 0; k < m; ++k) bound_sum[k] += fit.accuracy.parameters[k].cramer_rao;
  }
  for (int k = 0; k < m; ++k) {
    const double mean = fitted.col(k).mean();
    const double sd = std::sqrt((fitted.col(k).array() - mean).square().sum() / (seeds - 1));
    const double bound = bound_sum[k] / seeds;
    EXPECT_GT(sd / bound, 1.0 / 1.5) << truth.parameters[k].name << ": sd " << sd << " CR " << bound;
    EXPECT_LT(sd / bound, 1.5) << truth.parameters[k].name << ": sd " << sd << " CR " << bound;
  }
}

TEST(FrequencyFit, ReportsParametersTheDataCannotSeparate) {
  // Nr enters r' twice, as Nr and as Nr2: only their sum is determined.
  testing::TermModel t = roll_yaw_model();
  t.parameters[4].value = -3.0;
  t.parameters.push_back({"Nr2", -1.0});
  t.terms.push_back({'A', 2, 2, 1.0, 7, -1});
  FitModel model = fit_model(t);
  std::vector<MeasuredResponse> data = roll_yaw_data(model);
  testing::add_noise(data, 0.2, 0.01745, 7);
  const FrequencyFitResult fit = fit_frequency_responses(model, data);
  EXPECT_TRUE(std::isinf(fit.accuracy.parameters[4].cramer_rao));
  EXPECT_TRUE(std::isinf(fit.accuracy.parameters[7].cramer_rao));
  for (int k : {0, 1, 2, 3, 5, 6}) EXPECT_TRUE(std::isfinite(fit.accuracy.parameters[k].cramer_rao)) << k;
  EXPECT_FALSE(fit.accuracy.parameters[4].meets_guides);
  EXPECT_TRUE(fit.accuracy.parameters[0].meets_guides);
  EXPECT_NEAR(fit.values[4] + fit.values[7], -4.0, 0.05);
  ASSERT_EQ(fit.accuracy.notes.size(), 1u);
  EXPECT_NE(fit.accuracy.notes[0].find("determine Nr, Nr2 "), std::string::npos) << fit.accuracy.notes[0];
}

TEST(ParameterAccuracy, IsOrdinaryLeastSquaresStandardErrorForALine) {
  // r_i = a + b t_i - y_i: se(b) = s / sqrt(S_tt), se(a) = s sqrt(1/N + tbar^2 / S_tt),
  // corr(a, b) = -tbar / sqrt(S_tt / N + tbar^2), I_b = s / sqrt(sum t^2).
  const int n = 12;
  Eigen::MatrixXd jac(n, 2);
  Eigen::VectorXd r(n), t(n);
  for (int i = 0; i < n; ++i) {
    t[i] = 1.0 + 0.5 * i;
    jac(i, 0) = 1.0;
    jac(i, 1) = t[i];
    r[i] = 0.01 * std::sin(3.0 * i);
  }
  // Make r orthogonal to the columns, as at a least-squares solution.
  r -= jac * (jac.transpose() * jac).ldlt().solve(jac.transpose() * r);
  const ParameterAccuracy acc = parameter_accuracy(jac, r, {"a", "b"}, Eigen::Vector2d(2.0, 0.5));
  const double s = std::sqrt(r.squaredNorm() / (n - 2));
  const double tbar = t.mean();
  const double stt = (t.array() - tbar).square().sum();
  EXPECT_NEAR(acc.parameters[1].cramer_rao, s / std::sqrt(stt), 1e-12 * s);
  EXPECT_NEAR(acc.parameters[0].cramer_rao, s * std::sqrt(1.0 / n + tbar * tbar / stt), 1e-12 * s);
  EXPECT_NEAR(acc.parameters[1].insensitivity, s / std::sqrt(t.squaredNorm()), 1e-12 * s);
  EXPECT_NEAR(acc.correlation(0, 1), -tbar / std::sqrt(stt / n + tbar * tbar), 1e-12);
  EXPECT_NEAR(acc.parameters[1].cramer_rao_percent, 100.0 * acc.parameters[1].cramer_rao / 0.5, 1e-9);
  ASSERT_EQ(acc.correlated.size(), 1u);  // |r| ~ 0.95 >= 0.9
  EXPECT_EQ(acc.correlated[0].first, "a");
  EXPECT_EQ(acc.residuals, n);
}

void expect_input_error(const FitModel& model, const std::vector<MeasuredResponse>& data, const std::string& text) {
  try {
    fit_frequency_responses(model, data);
    ADD_FAILURE() << "no InputError, expected one containing: " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(FrequencyFit, BadRequestsAreInputErrorsThatSayWhat) {
  const FitModel model = fit_model(roll_yaw_model());
  const std::vector<MeasuredResponse> good = roll_yaw_data(model, 20);

  auto data = good;
  data[0].output = "q";
  expect_input_error(model, data, "pair 'dlat -> q': unknown output 'q' (did you mean 'p'?)");
  data = good;
  data[2].hz.clear();
  data[2].mag_db.clear();
  data[2].phase_deg.clear();
  data[2].coherence.clear();
  expect_input_error(model, data, "pair 'dlat -> r': no data to fit");
  data = good;
  data[1].from_hz = 100.0;
  data[1].to_hz = 200.0;
  expect_input_error(model, data, "pair 'dped -> r': no data to fit between 100 and 200 Hz");
  data = good;
  data[0].phase_deg.pop_back();
  expect_input_error(model, data, "pair 'dlat -> p': 20 frequencies but 20 magnitudes, 19 phases");
  data = good;
  data.push_back(good[0]);
  expect_input_error(model, data, "pair 'dlat -> p': given twice");
  data = good;
  data[0].coherence[3] = 1.2;
  expect_input_error(model, data, "coherence 1.2");
  expect_input_error(model, {}, "no input-output pair");

  FitModel wrong = model;
  wrong.outputs.push_back("phi");  // C and D have two rows
  expect_input_error(wrong, good, "C is 2 x 3, expected 3 x 3");
  wrong = model;
  wrong.parameters[1].value = 0.0005;  // tau_f below its lower bound 1e-3
  expect_input_error(wrong, good, "parameter 'tau_f' = 0.0005 lies outside its bounds");
  wrong = model;
  wrong.parameters[6].value = -0.01;
  expect_input_error(wrong, good, "the delay of input 'dped', parameter 'tau_ped', is negative");
}

}  // namespace
}  // namespace aerotune
