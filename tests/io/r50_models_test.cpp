// The shipped R-50 model files: they load, their eigenvalues are the
// published open-loop poles (the independent check on
// models/build_r50_models.py), the variants change only the rotor
// derivatives, and the JSON path reads exactly what the YAML path reads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "aerotune/lti/analysis.hpp"
#include "aerotune/io/model_file.hpp"

namespace aerotune {
namespace {

const std::string kDir = std::string(AEROTUNE_SOURCE_DIR) + "/";

Model load(const std::string& relative) { return load_model_file(kDir + relative); }

// Published open-loop poles of the 13-state model (r50-hover-model.md), to 4
// decimals, plus psi's integrator at the origin.
std::vector<std::complex<double>> published_poles() {
  const std::vector<std::pair<double, double>> half = {
      {0.3061, 0.0936},   {-0.4007, 0.0860},  {-0.5521, 0.0},     {-1.6996, 8.1918},
      {-2.6623, 11.5781}, {-6.2245, 8.1743},  {-20.1675, 4.6965}, {0.0, 0.0}};
  std::vector<std::complex<double>> out;
  for (const auto& [re, im] : half) {
    out.emplace_back(re, im);
    if (im != 0.0) out.emplace_back(re, -im);
  }
  return out;
}

// The computed pole nearest to `target` (each computed pole used once).
std::complex<double> take_nearest(std::vector<std::complex<double>>& pool,
                                  std::complex<double> target) {
  auto best = std::min_element(pool.begin(), pool.end(), [&](auto a, auto b) {
    return std::abs(a - target) < std::abs(b - target);
  });
  const auto value = *best;
  pool.erase(best);
  return value;
}

std::vector<std::complex<double>> pole_values(const StateSpace& sys) {
  std::vector<std::complex<double>> out;
  for (const auto& p : poles(sys)) out.push_back(p.value);
  return out;
}

// The rotor-flapping pair: the fastest complex pole (upper half-plane).
std::complex<double> flapping_pole(const StateSpace& sys) {
  std::complex<double> fastest = 0.0;
  for (const auto& p : poles(sys)) {
    if (p.value.imag() > 0.0 && std::abs(p.value) > std::abs(fastest)) fastest = p.value;
  }
  return fastest;
}

TEST(R50Models, NominalHasTheDocumentedLayout) {
  const Model m = load("models/r50-hover.yaml");
  EXPECT_EQ(m.name, "r50-hover");
  EXPECT_EQ(m.metadata.vehicle, "Yamaha R-50");
  EXPECT_EQ(m.metadata.condition, "hover");
  EXPECT_NE(m.metadata.source.find("Mettler"), std::string::npos);
  EXPECT_NE(m.metadata.source.find("dronefreak/system-identification-helicopter"),
            std::string::npos);
  const StateSpace& s = m.system;
  EXPECT_FALSE(s.is_discrete());
  EXPECT_EQ(channel_names(s.states()),
            (std::vector<std::string>{"u", "v", "p", "q", "phi", "theta", "a", "b", "w", "r",
                                      "rfb", "c", "d", "psi"}));
  EXPECT_EQ(channel_names(s.inputs()), (std::vector<std::string>{"dlat", "dlon", "dped", "dcol"}));
  EXPECT_EQ(channel_names(s.outputs()),
            (std::vector<std::string>{"phi", "theta", "psi", "hdot", "p", "q", "r"}));
  EXPECT_EQ(s.outputs()[s.output_index("hdot")].unit, "ft/s");
  EXPECT_EQ(s.states()[s.state_index("p")].unit, "rad/s");
  EXPECT_EQ(m.state_descriptions.size(), 14u);
  EXPECT_EQ(m.output_descriptions[3], "climb rate, hdot = -w (z is down)");
  // hdot = -w; psi' = r.
  EXPECT_EQ(s.c()(s.output_index("hdot"), s.state_index("w")), -1.0);
  EXPECT_EQ(s.c().row(s.output_index("hdot")).cwiseAbs().sum(), 1.0);
  EXPECT_EQ(s.a()(s.state_index("psi"), s.state_index("r")), 1.0);
  EXPECT_EQ(s.a().row(s.state_index("psi")).cwiseAbs().sum(), 1.0);
  EXPECT_EQ(s.d().cwiseAbs().sum(), 0.0);
  // A few entries straight from the derivative table (g = 32.2).
  EXPECT_EQ(s.a()(s.state_index("p"), s.state_index("b")), 166.1);
  EXPECT_EQ(s.a()(s.state_index("q"), s.state_index("a")), 82.57);
  EXPECT_EQ(s.a()(s.state_index("u"), s.state_index("theta")), -32.2);
  EXPECT_EQ(s.a()(s.state_index("a"), s.state_index("a")), -1.0 / 0.04631);
  EXPECT_EQ(s.b()(s.state_index("b"), s.input_index("dlat")), 0.1398 / 0.04631);
}

TEST(R50Models, NominalPolesAreThePublishedOnes) {
  const Model m = load("models/r50-hover.yaml");
  std::vector<std::complex<double>> computed = pole_values(m.system);
  const auto published = published_poles();
  ASSERT_EQ(computed.size(), published.size());
  for (const auto& target : published) {
    const std::complex<double> got = take_nearest(computed, target);
    // Published to 4 decimals: agree to within half a unit in the last place.
    EXPECT_LE(std::abs(got.real() - target.real()), 0.5e-4 + 1e-12) << got << " vs " << target;
    EXPECT_LE(std::abs(got.imag() - target.imag()), 0.5e-4 + 1e-12) << got << " vs " << target;
  }
  EXPECT_FALSE(is_stable(m.system));  // hover is unstable
  EXPECT_NEAR(spectral_abscissa(m.system), 0.3061, 0.5e-4);
}

TEST(R50Models, VariantsScaleOnlyTheRotorDerivatives) {
  const StateSpace nominal = load("models/r50-hover.yaml").system;
  struct Case {
    const char* file;
    double l_m_scale, tau_scale;
  };
  for (const Case& c : {Case{"models/r50-hover-soft-rotor.yaml", 0.8, 1.2},
                        Case{"models/r50-hover-stiff-rotor.yaml", 1.2, 0.8}}) {
    SCOPED_TRACE(c.file);
    const Model m = load(c.file);
    EXPECT_EQ(m.metadata.condition, "hover");
    EXPECT_EQ(m.metadata.extra.at("variant_of"), "r50-hover");
    const StateSpace& v = m.system;
    ASSERT_EQ(channel_names(v.states()), channel_names(nominal.states()));
    ASSERT_EQ(channel_names(v.outputs()), channel_names(nominal.outputs()));
    const int a = v.state_index("a"), b = v.state_index("b");
    const int p = v.state_index("p"), q = v.state_index("q");
    // Lb, Ma scaled.
    EXPECT_EQ(v.a()(p, b), 166.1 * c.l_m_scale);
    EXPECT_EQ(v.a()(q, a), 82.57 * c.l_m_scale);
    // The 1/tau_f terms of the flapping equations: -1/tau_f and X/tau_f.
    const double tau_f = 0.04631 * c.tau_scale;
    EXPECT_EQ(v.a()(a, a), -1.0 / tau_f);
    EXPECT_EQ(v.a()(b, b), -1.0 / tau_f);
    EXPECT_NEAR(v.a()(a, v.state_index("c")) * tau_f, 0.6439, 1e-14);
    EXPECT_NEAR(v.b()(b, v.input_index("dlat")) * tau_f, 0.1398, 1e-14);
    // Everything else is nominal, bit for bit.
    for (int i = 0; i < v.num_states(); ++i) {
      for (int j = 0; j < v.num_states(); ++j) {
        const bool rotor = i == a || i == b || (i == p && j == b) || (i == q && j == a);
        if (!rotor) {
          EXPECT_EQ(v.a()(i, j), nominal.a()(i, j)) << i << "," << j;
        }
        if (i == a || i == b) {
          EXPECT_EQ(v.a()(i, j) == 0.0, nominal.a()(i, j) == 0.0) << i << "," << j;
        }
      }
      for (int j = 0; j < v.num_inputs(); ++j) {
        if (i != a && i != b) {
          EXPECT_EQ(v.b()(i, j), nominal.b()(i, j)) << i << "," << j;
        }
      }
    }
    EXPECT_EQ(v.c(), nominal.c());
    EXPECT_EQ(v.d(), nominal.d());
  }
}

TEST(R50Models, NominalIsParametricWithTheRotorUncertain) {
  const Model m = load("models/r50-hover.yaml");
  ASSERT_TRUE(m.parametric.has_value());
  const ParametricStateSpace& p = *m.parametric;
  EXPECT_EQ(p.num_parameters(), 40);  // the published table: 29 stability, 11 control derivatives
  const std::vector<int> uncertain = uncertain_parameter_indices(p.parameters());
  ASSERT_EQ(uncertain.size(), 3u);
  const std::vector<std::pair<std::string, double>> rotor = {
      {"Lb", 166.1}, {"Ma", 82.57}, {"tau_f", 0.04631}};
  for (std::size_t i = 0; i < rotor.size(); ++i) {
    const ModelParameter& q = p.parameters()[uncertain[i]];
    EXPECT_EQ(q.name, rotor[i].first);
    EXPECT_EQ(q.value, rotor[i].second);
    EXPECT_EQ(q.uncertainty.kind, UncertaintyKind::kRange);
    EXPECT_EQ(q.uncertainty.lower, rotor[i].second * 0.8);
    EXPECT_EQ(q.uncertainty.upper, rotor[i].second * 1.2);
  }
  // The samples are two opposite vertices of that box.
  const Model soft = load("models/r50-hover-soft-rotor.yaml");
  const Model stiff = load("models/r50-hover-stiff-rotor.yaml");
  for (const int i : uncertain) {
    const ModelParameter& q = p.parameters()[i];
    const bool tau = q.name == "tau_f";
    EXPECT_EQ(soft.parametric->parameters()[i].value, tau ? q.uncertainty.upper : q.uncertainty.lower);
    EXPECT_EQ(stiff.parametric->parameters()[i].value, tau ? q.uncertainty.lower : q.uncertainty.upper);
  }
  // A sample file's model is the parametric model evaluated at its values.
  const StateSpace again = p.evaluate(soft.parametric->values());
  EXPECT_EQ(again.a(), soft.system.a());
  EXPECT_EQ(again.b(), soft.system.b());
}

TEST(R50Models, FlappingPoleMovesWithTheRotorTimeConstant) {
  const auto nominal = flapping_pole(load("models/r50-hover.yaml").system);
  const auto soft = flapping_pole(load("models/r50-hover-soft-rotor.yaml").system);
  const auto stiff = flapping_pole(load("models/r50-hover-stiff-rotor.yaml").system);
  EXPECT_NEAR(nominal.real(), -20.1675, 0.5e-4);
  EXPECT_NEAR(nominal.imag(), 4.6965, 0.5e-4);
  // Slower rotor (tau_f x 1.2) -> slower flapping pole, and the other way round.
  EXPECT_GT(soft.real(), nominal.real());
  EXPECT_LT(stiff.real(), nominal.real());
  EXPECT_LT(std::abs(soft), std::abs(nominal));
  EXPECT_GT(std::abs(stiff), std::abs(nominal));
  // Near 1/tau_f, as the reference says of the nominal one.
  EXPECT_NEAR(std::abs(soft.real()) * 0.04631 * 1.2, std::abs(nominal.real()) * 0.04631, 0.15);
  EXPECT_NEAR(std::abs(stiff.real()) * 0.04631 * 0.8, std::abs(nominal.real()) * 0.04631, 0.15);
}

TEST(R50Models, YawAndHeavePolesDoNotDependOnTheRotor) {
  // The yaw/heave block is driven by, but does not drive, the rotor states,
  // so its poles (-0.5521, -6.2245 +- 8.1743j) are the same in every variant.
  for (const char* file : {"models/r50-hover-soft-rotor.yaml", "models/r50-hover-stiff-rotor.yaml"}) {
    SCOPED_TRACE(file);
    std::vector<std::complex<double>> computed = pole_values(load(file).system);
    for (const std::complex<double> target : {std::complex<double>(-0.5521, 0.0),
                                              std::complex<double>(-6.2245, 8.1743),
                                              std::complex<double>(-6.2245, -8.1743)}) {
      const auto got = take_nearest(computed, target);
      EXPECT_LE(std::abs(got - target), 1e-4) << got;
    }
  }
}

TEST(R50Models, JsonFixtureReadsExactlyLikeTheYaml) {
  // tests/fixtures/spec/r50-hover.json was written from the YAML by PyYAML
  // (make_r50_hover_json.py): an independent parser, one number per line.
  const Model yaml = load("models/r50-hover.yaml");
  const Model json = load("tests/fixtures/spec/r50-hover.json");
  EXPECT_EQ(json.name, yaml.name);
  EXPECT_EQ(json.metadata.vehicle, yaml.metadata.vehicle);
  EXPECT_EQ(json.metadata.condition, yaml.metadata.condition);
  EXPECT_EQ(json.metadata.source, yaml.metadata.source);
  EXPECT_EQ(json.metadata.description, yaml.metadata.description);
  EXPECT_EQ(json.metadata.extra, yaml.metadata.extra);
  EXPECT_EQ(json.system.sample_time(), yaml.system.sample_time());
  EXPECT_EQ(json.system.a(), yaml.system.a());  // bit for bit
  EXPECT_EQ(json.system.b(), yaml.system.b());
  EXPECT_EQ(json.system.c(), yaml.system.c());
  EXPECT_EQ(json.system.d(), yaml.system.d());
  for (const auto& [j, y] : {std::pair(&json.system.states(), &yaml.system.states()),
                             std::pair(&json.system.inputs(), &yaml.system.inputs()),
                             std::pair(&json.system.outputs(), &yaml.system.outputs())}) {
    ASSERT_EQ(j->size(), y->size());
    for (std::size_t i = 0; i < j->size(); ++i) {
      EXPECT_EQ((*j)[i].name, (*y)[i].name);
      EXPECT_EQ((*j)[i].unit, (*y)[i].unit);
    }
  }
  EXPECT_EQ(json.state_descriptions, yaml.state_descriptions);
  EXPECT_EQ(json.input_descriptions, yaml.input_descriptions);
  EXPECT_EQ(json.output_descriptions, yaml.output_descriptions);
  ASSERT_TRUE(json.parametric.has_value());
  ASSERT_EQ(json.parametric->parameter_names(), yaml.parametric->parameter_names());
  for (int i = 0; i < yaml.parametric->num_parameters(); ++i) {
    const ModelParameter& j = json.parametric->parameters()[i];
    const ModelParameter& y = yaml.parametric->parameters()[i];
    EXPECT_EQ(j.value, y.value);
    EXPECT_EQ(j.uncertainty.kind, y.uncertainty.kind);
    EXPECT_EQ(j.uncertainty.lower, y.uncertainty.lower);
    EXPECT_EQ(j.uncertainty.upper, y.uncertainty.upper);
    EXPECT_EQ(j.lower, y.lower);
  }
}

}  // namespace
}  // namespace aerotune
