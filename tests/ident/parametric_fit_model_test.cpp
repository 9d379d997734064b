// A parametric model (the shipped R-50 fit structure) as a fit model: its
// response's Jacobian against central differences, and a fit to its own
// exact responses from the structure's start values.
#include "aerotune/ident/parametric_fit_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/ident/cifer_cost.hpp"
#include "aerotune/ident/frequency_fit.hpp"
#include "aerotune/ident/model_frequency_response.hpp"
#include "aerotune/ident/model_identification.hpp"
#include "ident/r50_structure.hpp"

namespace aerotune {
namespace {

TEST(ParametricFitModel, CarriesTheFileParametersFlagsAndDelays) {
  const FitModel m = testing::r50_fit_model();
  EXPECT_EQ(m.num_parameters(), 44);
  EXPECT_EQ(m.free_parameters().size(), 39u);
  EXPECT_FALSE(m.parameters[static_cast<std::size_t>(m.parameter_index("Kr"))].free);
  EXPECT_DOUBLE_EQ(m.parameters[static_cast<std::size_t>(m.parameter_index("tau_f"))].lower, 0.001);
  ASSERT_EQ(m.input_delays.size(), 4u);
  EXPECT_EQ(m.input_delays[3], m.parameter_index("tau_col"));
  EXPECT_NO_THROW(m.validate());
}

TEST(ParametricFitModel, ResponseJacobianMatchesCentralDifferences) {
  const FitModel model = testing::r50_fit_model();
  const Eigen::VectorXd v = model.values();
  ModelFrequencyResponseEvaluator eval(model, model.free_parameters());
  eval.set_values(v);
  ModelFrequencyResponse out;
  const std::vector<int> free = model.free_parameters();
  for (double w : {0.4, 6.0, 30.0}) {
    ASSERT_TRUE(eval.at_rad_s(w, out));
    for (std::size_t i = 0; i < free.size(); ++i) {
      const int k = free[i];
      const Eigen::MatrixXcd fd = testing::response_central_difference(model, v, k, w);
      // As relative sensitivities v_k dG/dv_k: the difference's rounding is
      // ~1e-16 |G| / h, i.e. ~1e-10 |G| after scaling by v_k.
      const double scale = std::abs(v[k]);
      EXPECT_LT(scale * (out.dg[i] - fd).norm(), 1e-6 * scale * fd.norm() + 1e-8 * out.g.norm())
          << model.parameters[static_cast<std::size_t>(k)].name << " at " << w << " rad/s";
    }
  }
}

TEST(ParametricFitModel, OwnExactResponsesGiveBackEveryFreeParameter) {
  const FitModel start = testing::r50_fit_model();
  const Eigen::VectorXd truth = testing::r50_published_values();
  const std::vector<MeasuredResponse> data = testing::r50_exact_data(truth);
  const IdentificationResult fit = identify_model(start, data, nullptr);
  EXPECT_EQ(fit.frequency.summary.termination, FitTermination::kConverged) << fit.frequency.summary.message;
  EXPECT_GT(fit.frequency.summary.initial_cost, 100.0);
  for (int k : start.free_parameters()) {
    EXPECT_NEAR(fit.values[k], truth[k], 1e-6 * std::abs(truth[k])) << start.parameters[static_cast<std::size_t>(k)].name;
  }
  for (const IdentifiedParameter& p : fit.parameters) {
    EXPECT_EQ(p.fitted, p.free) << p.name;
    if (p.free) {
      EXPECT_TRUE(std::isfinite(p.cramer_rao)) << p.name;
    }
  }
  EXPECT_LT(fit.frequency.average_cost, 1e-10);
}

TEST(ModelIdentification, TheIdentifiedModelCarriesTheBoundsAndThePadeStates) {
  const FitStructure& s = testing::r50_structure();
  IdentificationResult r;
  r.values = testing::r50_published_values(0.01);
  r.values[s.model.parametric->parameter_index("tau_ped")] = 0.0;  // identified as no delay
  for (const ModelParameter& p : s.model.parametric->parameters()) {
    IdentifiedParameter q;
    q.name = p.name;
    q.free = p.free;
    q.fitted = p.free;
    q.cramer_rao = p.name == "Lb" ? 3.5 : (p.name == "Nv" ? INFINITY : 0.01);
    r.parameters.push_back(q);
  }
  std::vector<InputDelay> delays;
  for (const FitDelay& d : s.delays) delays.push_back(d.delay);
  std::vector<std::string> notes;
  const ParametricStateSpace m = identified_parametric_model(*s.model.parametric, r, delays, &notes);
  EXPECT_EQ(m.nominal().num_states(), 14 + 3 * 2);  // tau_ped is 0: no states for it
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("dped"), std::string::npos);
  const ModelParameter& lb = m.parameters()[static_cast<std::size_t>(m.parameter_index("Lb"))];
  EXPECT_EQ(lb.uncertainty.kind, UncertaintyKind::kNormal);
  EXPECT_DOUBLE_EQ(lb.uncertainty.sd, 3.5);
  EXPECT_DOUBLE_EQ(lb.value, 166.1);
  EXPECT_EQ(m.parameters()[static_cast<std::size_t>(m.parameter_index("Nv"))].uncertainty.kind, UncertaintyKind::kNone);
  EXPECT_EQ(m.parameters()[static_cast<std::size_t>(m.parameter_index("Kr"))].uncertainty.kind, UncertaintyKind::kNone);
}

}  // namespace
}  // namespace aerotune
