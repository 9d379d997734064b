// The R-50 chain of the issue: the flight test of part 1
// (r50_flight_test.hpp: sweeps through the tuned controller, gusts,
// sensor noise), its JIO responses, the shipped fit structure
// (models/r50-hover.structure.yaml) fitted to them: the dominant
// derivatives against the truth and their Cramér-Rao bounds; and the
// reference spec tuned on a model fitted to them against the design tuned
// on the true model.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/ident/model_identification.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "ident/r50_flight_test.hpp"
#include "ident/r50_structure.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

// The flight test excites one axis at a time at 0.3-8 Hz and measures no
// body velocity; its coupling responses are below the turbulence (at the
// true parameters they cost 300-700 each). So the structure is the
// on-axis one (models/r50-hover-on-axis.structure.yaml): the on-axis
// pairs, the translational derivatives and the couplings held at their
// start values.
const FitStructure& structure() { return testing::r50_on_axis_structure(); }

// The structure's pairs from the flight test's JIO responses, each over
// the part of its band they cover.
std::vector<MeasuredResponse> flight_test_data() {
  const FrfResult& frf = testing::r50_flight_test();
  std::vector<MeasuredResponse> out;
  for (const FitPair& want : structure().pairs) {
    for (const FrfPair& p : frf.pairs) {
      if (p.input != want.input || p.output != want.output) continue;
      MeasuredResponse r;
      r.input = p.input;
      r.output = p.output;
      r.hz = frf.frequencies_hz;
      r.phase_deg = unwrapped_phase_deg(p.h);
      // The records are sampled (100 Hz) through the actuators' hold: the
      // responses carry the zero-order hold's half-sample lag, which the
      // continuous model must not (tune puts the hold back when it
      // discretises the plant).
      for (std::size_t k = 0; k < r.phase_deg.size(); ++k) r.phase_deg[k] += 180.0 * frf.frequencies_hz[k] * 0.01;
      for (const auto& h : p.h) r.mag_db.push_back(20.0 * std::log10(std::abs(h)));
      r.coherence = p.coherence;
      r.from_hz = want.from_hz;
      r.to_hz = want.to_hz;
      out.push_back(r);
    }
  }
  return out;
}

const IdentificationResult& chain_fit() {
  static const IdentificationResult fit = identify_model(testing::r50_fit_model(structure()), flight_test_data(), nullptr);
  return fit;
}

TEST(R50FitChain, DominantDerivativesComeBackWithinTwoCramerRaoBounds) {
  const IdentificationResult& fit = chain_fit();
  EXPECT_EQ(fit.frequency.summary.termination, FitTermination::kConverged) << fit.notes.back();
  EXPECT_EQ(fit.frequency.costs.size(), 6u);
  EXPECT_LT(fit.frequency.average_cost, 100.0) << fit.notes.back();  // the guide
  const Eigen::VectorXd truth = testing::r50_published_values(0.0);
  const FitModel model = testing::r50_fit_model();
  const auto within = [&](const char* name, double bounds) {
    const int k = model.parameter_index(name);
    const IdentifiedParameter& p = fit.parameters[static_cast<std::size_t>(k)];
    ASSERT_TRUE(p.fitted) << name;
    EXPECT_LT(std::abs(p.value - truth[k]), bounds * p.cramer_rao)
        << name << ": " << p.value << " truth " << truth[k] << " CR " << p.cramer_rao;
  };
  // The rotor, yaw damping and the on-axis control derivatives.
  for (const char* name : {"Lb", "Ma", "tau_f", "Nr", "Blat", "Alon", "Dlat", "Clon", "Zcol", "Nped"}) {
    within(name, 2.0);
  }
  // Zw is the heave pole's corner, 0.1 Hz, below the 0.4 Hz the responses
  // start at: its estimate lies more than two bounds off (the bound assumes white
  // residuals; these are correlated along the grid).
  within("Zw", 3.0);
}

// The structure of the design check: the on-axis structure with the source's
// delays, one on the collective only (docs/reference/flight-test-
// identification.md, sec. 3); the flown vehicle has none on the cyclics
// and pedal. Left free, those
// three trade against tau_f: the fit above puts 3 and 5 ms on dlat and
// dlon and returns tau_f 0.0372 s (truth 0.0463, 1.5 bounds off), and the
// roll and pitch designs tuned on that model have gain margins 2.2 and
// 2.4 dB below the true model's, the pitch phase margin 15 deg above.
FitModel source_delay_model() {
  FitModel m = testing::r50_fit_model(structure());
  for (const char* name : {"tau_lat", "tau_lon", "tau_ped"}) {
    FitParameter& p = m.parameters[static_cast<std::size_t>(m.parameter_index(name))];
    p.value = 0.0;
    p.free = false;
  }
  return m;
}

Model fitted_model() {
  const IdentificationResult fit = identify_model(source_delay_model(), flight_test_data(), nullptr);
  EXPECT_EQ(fit.frequency.summary.termination, FitTermination::kConverged) << fit.notes.back();
  std::vector<InputDelay> delays;
  for (const FitDelay& d : structure().delays) delays.push_back(d.delay);
  Model m;
  m.name = "fitted";
  m.parametric = identified_parametric_model(*structure().model.parametric, fit, delays);
  m.system = m.parametric->nominal();
  return m;
}

struct LoopMargin {
  std::string point;
  double gain_margin_db = 0.0;
  double phase_margin_deg = 0.0;
};

// The reference spec on `model` alone (as examples/r50-identification
// does), tuned from the spec's start values (one start, one thread: the
// two designs start alike), and its margins at the analysis points.
std::vector<LoopMargin> tuned_margins(const Model& model) {
  TuningSpec spec = testing::reference_spec();
  SpecModel only = spec.models[0];
  only.model = model;
  spec.models = {only};
  Architecture arch = build_architecture(spec);
  const std::vector<std::unique_ptr<Goal>> goals = make_spec_goals(spec, arch);
  TuneOptions options = spec.tuning;
  options.starts = 1;
  options.threads = 1;
  arch.set_parameter_values(tune(arch, goals, options, spec.goal_context).parameters);
  const ArchitectureAnalysis a = analyze_architecture(arch, analysis_options(spec));
  std::vector<LoopMargin> out;
  for (const LoopAnalysis& l : a.loops) {
    EXPECT_TRUE(l.valid) << l.point << ": " << l.note;
    out.push_back({l.point, l.margins.classical.gain_margin_db, l.margins.classical.phase_margin_deg});
  }
  return out;
}

TEST(R50FitChain, DesignOnTheFittedModelHasTheTrueDesignsRollPitchAndHeaveMargins) {
  const std::vector<LoopMargin> fitted = tuned_margins(fitted_model());
  const std::vector<LoopMargin> designed = tuned_margins(testing::reference_spec().models[0].model);
  ASSERT_EQ(fitted.size(), 4u);
  ASSERT_EQ(designed.size(), 4u);
  for (std::size_t i = 0; i < fitted.size(); ++i) {
    const std::string& point = fitted[i].point;
    ASSERT_EQ(point, designed[i].point);
    // The yaw loop is not held to it: its phase margin comes out 56 deg
    // against the true design's 48 (gain margin, at Nyquist, 27.3 dB
    // against 25.7). The couplings into yaw (Np, Nv, Nw, Ncol), held at the
    // structure's start values, account for it: at their true values it is
    // 46.6 deg. The time stage does not recover them from 2-3-1-1 records
    // flown under this flight test's gusts: output error models no process
    // noise, and they come back many bounds off (Np -5.6 against -3.5,
    // Nv 0.95 against 0.30), which moves the margins further.
    if (point == "dped") continue;
    // Heave's gain margin is at Nyquist (26.5 dB), a shallow minimum; it
    // holds here (0.6 dB).
    EXPECT_NEAR(fitted[i].gain_margin_db, designed[i].gain_margin_db, 1.0) << point;
    EXPECT_NEAR(fitted[i].phase_margin_deg, designed[i].phase_margin_deg, 5.0) << point;
  }
}

}  // namespace
}  // namespace aerotune
