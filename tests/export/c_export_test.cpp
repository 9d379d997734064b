// The gains header's numbers, checked against the blocks' closed forms and
// read back from the text; the literal printer; name and input errors.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <cstring>
#include <tuple>
#include <map>
#include <random>
#include <regex>
#include <sstream>

#include "aerotune/core/constants.hpp"
#include "aerotune/blocks/factory.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/export/c_export.hpp"
#include "aerotune/export/c_literal.hpp"
#include "aerotune/export/difference_equation.hpp"
#include "export/export_test_helpers.hpp"

namespace aerotune {
namespace {


// ---------------------------------------------------------------------------
// Literals

TEST(CLiteral, ReadsBackExactlyInDouble) {
  std::mt19937_64 bits(42);
  int checked = 0;
  while (checked < 20000) {
    const std::uint64_t u = bits();
    double v;
    std::memcpy(&v, &u, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string text = c_literal(v, CPrecision::kDouble);
    ASSERT_EQ(std::strtod(text.c_str(), nullptr), v) << text;
    ASSERT_NE(text.find_first_of(".e"), std::string::npos) << text;
    ++checked;
  }
}

TEST(CLiteral, ReadsBackExactlyInFloat) {
  std::mt19937 bits(7);
  int checked = 0;
  while (checked < 20000) {
    const std::uint32_t u = bits();
    float f;
    std::memcpy(&f, &u, sizeof f);
    if (!std::isfinite(f)) continue;
    // A double near the float, so the export has to round it.
    const double v = static_cast<double>(f) * (1.0 + 1e-12);
    if (!(std::abs(v) <= FLT_MAX)) continue;
    const std::string text = c_literal(v, CPrecision::kFloat);
    ASSERT_EQ(text.back(), 'f') << text;
    ASSERT_EQ(std::strtof(text.substr(0, text.size() - 1).c_str(), nullptr), static_cast<float>(v))
        << text;
    ++checked;
  }
}

TEST(CLiteral, StaysFloatingPointForIntegersAndSpellsTheFormats) {
  EXPECT_EQ(c_literal(1.0, CPrecision::kDouble), "1.0");
  EXPECT_EQ(c_literal(-2.0, CPrecision::kFloat), "-2.0f");
  EXPECT_EQ(c_literal(-0.0, CPrecision::kDouble), "-0.0");
  EXPECT_EQ(c_literal(0.01, CPrecision::kDouble), "0.01");  // %.17g drops trailing zeros
  EXPECT_EQ(c_literal(0.1, CPrecision::kDouble), "0.10000000000000001");
  EXPECT_EQ(c_literal(0.1, CPrecision::kFloat), "0.100000001f");
  EXPECT_EQ(c_literal(1e300, CPrecision::kDouble), "1.0000000000000001e+300");
}

TEST(CLiteral, RejectsWhatCCannotSpell) {
  EXPECT_THROW(c_literal(INFINITY, CPrecision::kDouble), InputError);
  EXPECT_THROW(c_literal(NAN, CPrecision::kFloat), InputError);
  try {
    c_literal(1e39, CPrecision::kFloat, "parameter roll.c");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("parameter roll.c = 1e+39 is beyond the float range"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(c_literal(1e39, CPrecision::kDouble), "9.9999999999999994e+38");
}

// ---------------------------------------------------------------------------
// Difference equations against the closed forms of the three filters

const Block& block_named(const Architecture& arch, const std::string& name) {
  for (const auto& inst : arch.diagram().blocks) {
    if (inst.block->name() == name) return *inst.block;
  }
  throw std::runtime_error("no block " + name);
}

TEST(DifferenceEquation, FeedforwardIsCTimesZMinusAOverZMinusB) {
  const Architecture arch = testing::tuned_reference_architecture();
  const DifferenceEquation eq = difference_equation(block_named(arch, "roll.ff").realization(), 0, 0);
  const double a = 0.3, b = 0.6, c = 0.1;  // testing::feedforward_gains()
  ASSERT_EQ(eq.b.size(), 2u);
  EXPECT_NEAR(eq.b[0], c, 1e-16);
  EXPECT_NEAR(eq.b[1], -a * c, 1e-16);
  EXPECT_EQ(eq.a[0], 1.0);
  EXPECT_NEAR(eq.a[1], -b, 1e-16);
}

// ZOH of w^2/(s+w)^2 with states (ref, rate), worked by hand with p = e^(-wT):
//   ref:  ((1 - p - wTp) z + (p^2 - p + wTp)) / (z - p)^2
//   rate: (w^2 T p (z - 1)) / (z - p)^2
TEST(DifferenceEquation, CommandFilterIsTheZeroOrderHoldOfTheDoublePole) {
  const Architecture arch = testing::tuned_reference_architecture();
  const StateSpace& r = block_named(arch, "roll.cf").realization();
  const double w = 2 * kPi * 1.3, T = 0.01, p = std::exp(-w * T);
  const DifferenceEquation ref = difference_equation(r, 0, 0);
  const DifferenceEquation rate = difference_equation(r, 1, 0);
  EXPECT_NEAR(ref.a[1], -2 * p, 1e-14);
  EXPECT_NEAR(ref.a[2], p * p, 1e-14);
  EXPECT_NEAR(ref.b[0], 0.0, 1e-15);
  EXPECT_NEAR(ref.b[1], 1 - p - w * T * p, 1e-14);
  EXPECT_NEAR(ref.b[2], p * p - p + w * T * p, 1e-14);
  EXPECT_NEAR(rate.b[0], 0.0, 1e-15);
  EXPECT_NEAR(rate.b[1], w * w * T * p, 1e-13);
  EXPECT_NEAR(rate.b[2], -w * w * T * p, 1e-13);
  EXPECT_EQ(rate.a, ref.a);
}

// Tustin with pre-warp at wz, s = K (z-1)/(z+1), K = wz / tan(wz T / 2), of
// (wp^2/wz^2)(s^2 + 2 zz wz s + wz^2)/(s + wp)^2, expanded by hand.
TEST(DifferenceEquation, NotchIsThePrewarpedTustinOfTheDesign) {
  const Architecture arch = testing::tuned_reference_architecture();
  for (const auto& [name, wz, zz] : {std::tuple{"roll.notch", 11.880, 0.2241},
                                     std::tuple{"pitch.notch", 8.366, 0.2032}}) {
    const double wp = 30.0, T = 0.01, K = wz / std::tan(wz * T / 2), k = wp * wp / (wz * wz);
    const double n0 = K * K + 2 * zz * wz * K + wz * wz, n1 = -2 * K * K + 2 * wz * wz,
                 n2 = K * K - 2 * zz * wz * K + wz * wz;
    const double d0 = K * K + 2 * wp * K + wp * wp, d1 = -2 * K * K + 2 * wp * wp,
                 d2 = K * K - 2 * wp * K + wp * wp;
    const DifferenceEquation eq = difference_equation(block_named(arch, name).realization(), 0, 0);
    EXPECT_NEAR(eq.b[0], k * n0 / d0, 1e-13) << name;
    EXPECT_NEAR(eq.b[1], k * n1 / d0, 1e-13) << name;
    EXPECT_NEAR(eq.b[2], k * n2 / d0, 1e-13) << name;
    EXPECT_NEAR(eq.a[1], d1 / d0, 1e-13) << name;
    EXPECT_NEAR(eq.a[2], d2 / d0, 1e-13) << name;
    // Unity DC gain: H(1) = sum b / sum a.
    EXPECT_NEAR((eq.b[0] + eq.b[1] + eq.b[2]) / (eq.a[0] + eq.a[1] + eq.a[2]), 1.0, 1e-12) << name;
  }
}

// A random system: the polynomial ratio equals C (zI - A)^-1 B + D.
TEST(DifferenceEquation, EqualsTheStateSpaceResponseOfARandomSystem) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 1; n <= 4; ++n) {
    Eigen::MatrixXd a(n, n), b(n, 2), c(2, n), d(2, 2);
    for (auto* m : {&a, &b, &c, &d}) {
      for (Eigen::Index i = 0; i < m->size(); ++i) m->data()[i] = u(gen);
    }
    const StateSpace sys(a, b, c, d, 0.01);
    for (int o = 0; o < 2; ++o) {
      for (int i = 0; i < 2; ++i) {
        const DifferenceEquation eq = difference_equation(sys, o, i);
        for (const std::complex<double> z : {std::complex<double>(1.7, 0.3), std::polar(1.0, 0.4)}) {
          std::complex<double> num = 0, den = 0;
          for (int k = 0; k <= n; ++k) {
            num = num * z + eq.b[k];
            den = den * z + eq.a[k];
          }
          const Eigen::MatrixXcd zi_a = z * Eigen::MatrixXcd::Identity(n, n) - a.cast<std::complex<double>>();
          const std::complex<double> want =
              (c.row(o).cast<std::complex<double>>() * zi_a.lu().solve(b.col(i).cast<std::complex<double>>()))(0, 0) +
              d(o, i);
          EXPECT_NEAR(std::abs(num / den - want), 0.0, 1e-12 * (1 + std::abs(want))) << n;
        }
      }
    }
  }
  EXPECT_THROW(difference_equation(StateSpace(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(1, 1),
                                              Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(1, 1), 0.01),
                                   1, 0),
               InputError);
}

// ---------------------------------------------------------------------------
// The gains header, read back

// "#define NAME VALUE" lines of a header (VALUE up to a comment).
std::map<std::string, std::string> defines_of(const std::string& text) {
  std::map<std::string, std::string> out;
  const std::regex line(R"(^#define (\w+)(\(\w+\))? +(.*?)( +/\*.*\*/)?$)");
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (std::regex_match(l, m, line)) out[m[1]] = m[3];
  }
  return out;
}

// A parenthesised literal "(0.35)" or "(0.35f)" as a double.
double literal_value(const std::string& text, bool single) {
  std::string t = text;
  if (t.size() >= 2 && t.front() == '(' && t.back() == ')') t = t.substr(1, t.size() - 2);
  if (single) {
    EXPECT_EQ(t.back(), 'f') << text;
    return static_cast<double>(std::strtof(t.substr(0, t.size() - 1).c_str(), nullptr));
  }
  return std::strtod(t.c_str(), nullptr);
}

// A braced initialiser "{1.0, -2.0}" as doubles.
std::vector<double> initializer_values(const std::string& text, bool single) {
  std::vector<double> out;
  std::string body = text.substr(1, text.size() - 2);
  std::istringstream in(body);
  for (std::string item; std::getline(in, item, ',');) {
    while (!item.empty() && item.front() == ' ') item.erase(0, 1);
    out.push_back(literal_value(item, single));
  }
  return out;
}

ExportProvenance sample_provenance() {
  ExportProvenance p;
  p.exported_utc = "2026-02-03T04:05:06Z";
  p.spec_path = "specs/r50-inner-loop.yaml";
  p.spec_hash = "fnv1a64:0123456789abcdef";
  p.gains_path = "out/gains.yaml";
  p.model_hashes = {"fnv1a64:1111111111111111"};  // the first model only
  p.gains.spec_path = "specs/r50-inner-loop.yaml";
  p.gains.spec_hash = "fnv1a64:0123456789abcdef";
  p.gains.engine_version = "0.1.0";
  p.gains.seed = 1234;
  p.gains.backend = "ipopt";
  p.gains.created_utc = "2026-02-01T00:00:00Z";
  p.gains.soft = 0.396;
  p.gains.hard = 0.9991;
  p.gains.feasible = true;
  p.gains.goals = {{"disk_margin", "disk_margin", "r50-hover-soft-rotor", true, 0.9991},
                   {"tracking(roll)", "step_tracking", "r50-hover", false, 0.396},
                   {"sensitivity_low(yaw)", "sensitivity", "r50-hover", true, INFINITY}};
  return p;
}

class GainsHeader : public ::testing::TestWithParam<CPrecision> {};

TEST_P(GainsHeader, EveryParameterReadsBackExactly) {
  const bool single = GetParam() == CPrecision::kFloat;
  const Architecture arch = testing::tuned_reference_architecture();
  CExportOptions options;
  options.precision = GetParam();
  const auto defs = defines_of(export_c(arch, sample_provenance(), options).gains_header);
  // roll, pitch: cf 2, pid 4, ff 3, notch 4, sign 1, sat 2, aw_sign 1; yaw
  // without notch; heave: cf 2, pi 3, ff 3, sign 1, sat 2, aw_sign 1.
  ASSERT_EQ(arch.num_parameters(), 17 + 17 + 13 + 12);
  ASSERT_EQ(arch.tunable_parameters().size(), 23u);
  for (int i = 0; i < arch.num_parameters(); ++i) {
    std::string macro = "AEROTUNE_";
    for (char c : arch.parameter_ref(i).name) macro += c == '.' ? '_' : static_cast<char>(std::toupper(c));
    ASSERT_TRUE(defs.count(macro)) << macro;
    const double v = arch.parameter(i).value;
    EXPECT_EQ(literal_value(defs.at(macro), single), single ? static_cast<double>(static_cast<float>(v)) : v)
        << macro << " = " << defs.at(macro);
  }
  EXPECT_EQ(literal_value(defs.at("AEROTUNE_SAMPLE_TIME_S"), single),
            single ? static_cast<double>(0.01f) : 0.01);
  EXPECT_EQ(defs.at("AEROTUNE_ROLL_KP"), single ? "(0.349999994f)" : "(0.34999999999999998)");
  EXPECT_EQ(defs.at("AEROTUNE_PITCH_SIGN_K"), single ? "(-1.0f)" : "(-1.0)");
  EXPECT_TRUE(defs.count(single ? "AEROTUNE_GAINS_PRECISION_FLOAT" : "AEROTUNE_GAINS_PRECISION_DOUBLE"));
}

TEST_P(GainsHeader, FilterCoefficientsAreTheBlocksRealisations) {
  const bool single = GetParam() == CPrecision::kFloat;
  const Architecture arch = testing::tuned_reference_architecture();
  CExportOptions options;
  options.precision = GetParam();
  const auto defs = defines_of(export_c(arch, sample_provenance(), options).gains_header);
  const auto rounded = [&](double v) { return single ? static_cast<double>(static_cast<float>(v)) : v; };
  // Feedforward c (z - a)/(z - b), from the header alone.
  const double a = literal_value(defs.at("AEROTUNE_ROLL_A"), single);
  const double b = literal_value(defs.at("AEROTUNE_ROLL_B"), single);
  const double c = literal_value(defs.at("AEROTUNE_ROLL_C"), single);
  EXPECT_EQ(defs.at("AEROTUNE_ROLL_FF_ORDER"), "1");
  EXPECT_NEAR(literal_value(defs.at("AEROTUNE_ROLL_FF_B0"), single), c, single ? 1e-8 : 1e-16);
  EXPECT_NEAR(literal_value(defs.at("AEROTUNE_ROLL_FF_B1"), single), -a * c, single ? 1e-8 : 1e-16);
  EXPECT_NEAR(literal_value(defs.at("AEROTUNE_ROLL_FF_A1"), single), -b, single ? 1e-8 : 1e-16);
  // Multi-output command filter: one numerator per output, shared denominator.
  for (const char* m : {"AEROTUNE_ROLL_CF_A1", "AEROTUNE_ROLL_CF_A2", "AEROTUNE_ROLL_CF_REF_B2",
                        "AEROTUNE_ROLL_CF_RATE_B1", "AEROTUNE_HEAVE_CF_REF_B1", "AEROTUNE_PITCH_NOTCH_B2",
                        "AEROTUNE_PITCH_NOTCH_A2"}) {
    EXPECT_TRUE(defs.count(m)) << m;
  }
  EXPECT_FALSE(defs.count("AEROTUNE_YAW_NOTCH_B0"));  // no notch on yaw
  EXPECT_FALSE(defs.count("AEROTUNE_ROLL_PID_B0"));   // the PID is not a single-input filter
  // Every realisation entry, exactly as the block holds it.
  for (const auto& inst : arch.diagram().blocks) {
    if (inst.block->type() == "saturation") continue;
    std::string base = "AEROTUNE_";
    for (char ch : inst.block->name()) base += ch == '.' ? '_' : static_cast<char>(std::toupper(ch));
    const StateSpace& r = inst.block->realization();
    const std::pair<const char*, const Eigen::MatrixXd*> mats[] = {
        {"_SS_A", &r.a()}, {"_SS_B", &r.b()}, {"_SS_C", &r.c()}, {"_SS_D", &r.d()}};
    for (const auto& [suffix, m] : mats) {
      if (m->size() == 0) {
        EXPECT_FALSE(defs.count(base + suffix)) << base + suffix;
        continue;
      }
      ASSERT_TRUE(defs.count(base + suffix)) << base + suffix;
      const std::vector<double> v = initializer_values(defs.at(base + suffix), single);
      ASSERT_EQ(static_cast<Eigen::Index>(v.size()), m->size()) << base + suffix;
      for (Eigen::Index i = 0; i < m->rows(); ++i) {
        for (Eigen::Index j = 0; j < m->cols(); ++j) {
          EXPECT_EQ(v[i * m->cols() + j], rounded((*m)(i, j))) << base + suffix << "(" << i << "," << j << ")";
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Precisions, GainsHeader, ::testing::Values(CPrecision::kDouble, CPrecision::kFloat),
                         [](const auto& info) {
                           return std::string(info.param == CPrecision::kFloat ? "Float" : "Double");
                         });

TEST(GainsHeaderText, BannerCarriesTheProvenance) {
  const Architecture arch = testing::tuned_reference_architecture();
  const std::string h = export_c(arch, sample_provenance()).gains_header;
  for (const char* want :
       {"AUTOMATICALLY GENERATED by aerotune", "DO NOT EDIT", " * Exported:    2026-02-03T04:05:06Z",
        " * Spec:        specs/r50-inner-loop.yaml (fnv1a64:0123456789abcdef)",
        " * Gains file:  out/gains.yaml",
        "engine 0.1.0, backend ipopt, seed 1234, on 2026-02-01T00:00:00Z",
        " * Models:      r50-hover (fnv1a64:1111111111111111), r50-hover-soft-rotor, "
        "r50-hover-stiff-rotor",
        " * Result:      feasible, hard 0.9991, soft 0.396",
        " *   hard disk_margin [disk_margin] on r50-hover-soft-rotor: 0.9991 (met)",
        " *   soft tracking(roll) [step_tracking] on r50-hover: 0.396",
        " *   hard sensitivity_low(yaw) [sensitivity] on r50-hover: inf (NOT met)",
        " * Precision:   double; sample time 0.01 s (100 Hz)", "#ifndef AEROTUNE_GAINS_H_",
        "#define AEROTUNE_GAINS_H_", "#endif /* AEROTUNE_GAINS_H_ */",
        "#define AEROTUNE_DLAT_MIN", "#define AEROTUNE_ROLL_PID_ANTIWINDUP_GAIN",
        "#define AEROTUNE_HEAVE_PI_ANTIWINDUP_GAIN"}) {
    EXPECT_NE(h.find(want), std::string::npos) << "missing: " << want << "\n" << h.substr(0, 3000);
  }
  const auto defs = defines_of(h);
  EXPECT_EQ(defs.at("AEROTUNE_DLAT_MIN"), "AEROTUNE_ROLL_SAT_LOWER");
  EXPECT_EQ(defs.at("AEROTUNE_DLON_MAX"), "AEROTUNE_PITCH_SAT_UPPER");
  EXPECT_EQ(defs.at("AEROTUNE_ROLL_PID_ANTIWINDUP_GAIN"), "AEROTUNE_ROLL_KAW");
  EXPECT_EQ(literal_value(defs.at("AEROTUNE_ROLL_KAW"), false), 10.0);
  EXPECT_EQ(h.find("WARNING"), std::string::npos);
}

TEST(GainsHeaderText, DeterministicAndWarnsWhenTheSpecChanged) {
  const Architecture arch = testing::tuned_reference_architecture();
  ExportProvenance p = sample_provenance();
  EXPECT_EQ(export_c(arch, p).gains_header, export_c(arch, p).gains_header);
  p.spec_hash = "fnv1a64:ffffffffffffffff";
  p.gains.models = {"r50-hover"};
  const CExport out = export_c(arch, p);
  ASSERT_EQ(out.warnings.size(), 2u);
  EXPECT_NE(out.warnings[0].find("differs from the one the gains were tuned with"), std::string::npos);
  EXPECT_NE(out.warnings[1].find("tuned for models [r50-hover]"), std::string::npos);
  EXPECT_NE(out.gains_header.find(" * WARNING:     the spec (fnv1a64:ffffffffffffffff) differs"),
            std::string::npos);
}

TEST(GainsHeaderText, PrefixNamesEverything) {
  const Architecture arch = testing::tuned_reference_architecture();
  CExportOptions options;
  options.prefix = "R50_inner";
  options.header_file = "r50_gains.h";
  const CExport out = export_c(arch, sample_provenance(), options);
  EXPECT_EQ(out.controller_header_file, "r50_inner_controller.h");
  EXPECT_EQ(out.controller_source_file, "r50_inner_controller.c");
  EXPECT_NE(out.gains_header.find("#define R50_INNER_ROLL_KP "), std::string::npos);
  EXPECT_EQ(out.gains_header.find("AEROTUNE_"), std::string::npos);
  EXPECT_NE(out.controller_header.find("void r50_inner_controller_step(r50_inner_controller_state* state"),
            std::string::npos);
  EXPECT_NE(out.controller_header.find("#define R50_INNER_NAME(id) r50_inner_##id"), std::string::npos);
  EXPECT_NE(out.controller_source.find("#include \"r50_gains.h\""), std::string::npos);
  // Measurements carry the models' units (the climb rate is in ft/s).
  EXPECT_NE(out.controller_header.find("#define R50_INNER_MEASUREMENT_HDOT  6  /* hdot [ft/s] */"),
            std::string::npos)
      << out.controller_header;
}

// ---------------------------------------------------------------------------
// Errors

std::string export_error(const Architecture& arch, const CExportOptions& options) {
  try {
    export_c(arch, sample_provenance(), options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CExportErrors, PrefixAndHeaderNameMustBeUsableInC) {
  const Architecture arch = testing::tuned_reference_architecture();
  for (const char* bad : {"", "1abc", "my-ctrl", "_x", "a b", "r50_", "r50__x"}) {
    CExportOptions options;
    options.prefix = bad;
    EXPECT_NE(export_error(arch, options).find("--prefix '" + std::string(bad) + "': must be a C identifier"),
              std::string::npos)
        << bad;
  }
  CExportOptions options;
  options.header_file = "out/gains.h";
  EXPECT_NE(export_error(arch, options).find("must be a plain file name"), std::string::npos);
  options.header_file = "aerotune_controller.h";  // would shadow the controller's own header
  EXPECT_NE(export_error(arch, options).find("the #include would be ambiguous: name the gains header "
                                             "e.g. 'aerotune_gains.h'"),
            std::string::npos);
}

TEST(CExportErrors, ValueBeyondFloatNamesTheParameter) {
  Architecture arch = testing::tuned_reference_architecture();
  arch.set_parameter(arch.parameter_index("yaw.c"), 1e39);
  CExportOptions options;
  options.precision = CPrecision::kFloat;
  const std::string e = export_error(arch, options);
  EXPECT_NE(e.find("specs/r50-inner-loop.yaml: parameter yaw.c = 1e+39 is beyond the float range; "
                   "export with --double"),
            std::string::npos)
      << e;
  options.precision = CPrecision::kDouble;
  EXPECT_EQ(export_error(arch, options), "");
}

// Signals "r.x" and "r_x" would both be R_X in C: refused, naming both.
TEST(CExportErrors, TwoNamesForOneCIdentifierAreRefused) {
  const auto block = [](const std::string& type, const std::string& name, std::vector<double> signs = {}) {
    BlockSpec spec;
    spec.type = type;
    spec.name = name;
    spec.sample_time = 0.01;
    spec.signs = std::move(signs);
    return make_block(spec);
  };
  Diagram d;
  d.sample_time = 0.01;
  d.inputs = {"r.x", "r_x"};
  d.blocks.push_back({block("sum", "e", {1, 1, -1}), {"r.x", "r_x", "y"}, {"e"}, ""});
  d.blocks.push_back({block("gain", "k"), {"e"}, {"u"}, ""});
  d.plant_inputs = {"u"};
  d.plant_outputs = {"y"};
  std::vector<std::unique_ptr<Block>> plants;
  const StateSpace model(Eigen::MatrixXd::Constant(1, 1, 0.9), Eigen::MatrixXd::Constant(1, 1, 0.1),
                         Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Zero(1, 1), 0.01,
                         {}, {{"u", ""}}, {{"y", ""}});
  plants.push_back(testing::plant_block(model, 0.01));
  const Architecture arch(std::move(d), std::move(plants), {"toy"});
  const std::string e = export_error(arch, {});
  EXPECT_NE(e.find("signal 'r.x' and signal 'r_x' would both be named 'AEROTUNE_SIGNAL_R_X' in C"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace aerotune
