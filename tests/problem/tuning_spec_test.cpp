// Tuning spec files: the shipped reference spec, error locations, explicit
// architectures, the expansion round trip, and gains files.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <fstream>
#include <functional>

#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "io/io_test_helpers.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

using testing::error_of;
using testing::read;
using testing::source;

// A spec text placed in specs/ so its relative model paths resolve.
std::string spec_path() { return source("specs/r50-inner-loop.yaml"); }

TEST(TuningSpec, ReferenceSpecMatchesTheReferenceProblem) {
  const TuningSpec s = load_tuning_spec(spec_path());
  ASSERT_EQ(s.models.size(), 3u);
  EXPECT_EQ(s.models[0].name, "nominal");
  EXPECT_EQ(s.models[1].name, "soft-rotor");
  EXPECT_EQ(s.models[2].name, "stiff-rotor");
  ASSERT_TRUE(s.template_table.has_value());
  EXPECT_DOUBLE_EQ(s.diagram.sample_time, 0.01);
  const auto& axes = s.template_table->axes;
  ASSERT_EQ(axes.size(), 4u);
  EXPECT_EQ(axes[0].actuator, "dlat");
  EXPECT_EQ(axes[1].sign, -1.0);  // positive dlon pitches the nose down
  EXPECT_DOUBLE_EQ(axes[0].notch->wz_rad_s, 11.880);
  EXPECT_DOUBLE_EQ(axes[1].notch->zz, 0.2032);
  EXPECT_FALSE(axes[2].notch.has_value());
  EXPECT_DOUBLE_EQ(axes[3].wn_hz, 0.8);
  // Against the table the tests state independently (support/reference_problem.hpp).
  const CascadedInnerLoopSpec table = testing::reference_table();
  ASSERT_EQ(table.axes.size(), axes.size());
  for (std::size_t a = 0; a < axes.size(); ++a) {
    EXPECT_EQ(axes[a].name, table.axes[a].name);
    EXPECT_EQ(axes[a].actuator, table.axes[a].actuator);
    EXPECT_EQ(axes[a].sign, table.axes[a].sign);
    EXPECT_EQ(axes[a].angle, table.axes[a].angle);
    EXPECT_EQ(axes[a].rate, table.axes[a].rate);
    EXPECT_EQ(axes[a].wn_hz, table.axes[a].wn_hz);
    ASSERT_EQ(axes[a].notch.has_value(), table.axes[a].notch.has_value()) << axes[a].name;
    if (axes[a].notch) {
      EXPECT_EQ(axes[a].notch->wz_rad_s, table.axes[a].notch->wz_rad_s);
      EXPECT_EQ(axes[a].notch->zz, table.axes[a].notch->zz);
      EXPECT_EQ(axes[a].notch->wp_rad_s, table.axes[a].notch->wp_rad_s);
      EXPECT_EQ(axes[a].notch->zp, table.axes[a].notch->zp);
    }
  }
  const Architecture arch = build_architecture(s);
  EXPECT_EQ(arch.tunable_parameters().size(), 23u);
  const auto grid = frequency_grid_rad_s(s);
  ASSERT_EQ(grid.size(), 400u);
  EXPECT_NEAR(grid.front(), 2 * M_PI * 0.01, 1e-15);
  EXPECT_LT(grid.back(), M_PI / 0.01);
  EXPECT_GT(grid.back(), 0.99 * M_PI / 0.01);
}

TEST(TuningSpec, ErrorsNameFileLineAndKeyPath) {
  std::string text = read(spec_path());
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto pos = t.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    t.replace(pos, from.size(), to);
    return t;
  };
  const std::string where = source("specs/x.yaml");
  // A typo'd key: suggestion and the line of the key.
  std::string msg = error_of([&] { parse_tuning_spec(with("      rate: p\n", "      rte: p\n"), where); });
  EXPECT_NE(msg.find(where + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("architecture.axes.roll"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'rate'"), std::string::npos) << msg;
  // A bad sign.
  msg = error_of([&] { parse_tuning_spec(with("sign: -1", "sign: -2"), where); });
  EXPECT_NE(msg.find("architecture.axes.pitch.sign: must be +1 or -1"), std::string::npos) << msg;
  // An unknown gain name on an axis.
  msg = error_of([&] { parse_tuning_spec(with("kD: {start: 0.06", "kd: {start: 0.06"), where); });
  EXPECT_NE(msg.find("has no parameter 'kd' (did you mean 'kD'?)"), std::string::npos) << msg;
  // A start value outside its bounds.
  msg = error_of([&] { parse_tuning_spec(with("kP: {start: 0.3,", "kP: {start: 30,"), where); });
  EXPECT_NE(msg.find(where), std::string::npos) << msg;
  EXPECT_NE(msg.find("kP"), std::string::npos) << msg;
  // A missing model file names the file and where it was referenced.
  msg = error_of([&] { parse_tuning_spec(with("r50-hover-soft-rotor.yaml", "r50-hover-sof.yaml"), where); });
  EXPECT_NE(msg.find("r50-hover-sof.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("referenced at " + where + ":"), std::string::npos) << msg;
  // An actuator the models do not have.
  msg = error_of([&] { parse_tuning_spec(with("actuator: dped", "actuator: dpedal"), where); });
  EXPECT_NE(msg.find("has no input 'dpedal' (did you mean 'dped'?)"), std::string::npos) << msg;
}

// The expansion printed by `spec expand` loads in place of the template
// and gives the same closed loop.
TEST(TuningSpec, ExpandedDiagramRoundTrips) {
  const TuningSpec s = load_tuning_spec(spec_path());
  std::string text = read(spec_path());
  const auto start = text.find("architecture:");
  const auto end = text.find("frequency_grid:");
  ASSERT_NE(start, std::string::npos);
  text = text.substr(0, start) + diagram_to_yaml(s.diagram) + "\n" + text.substr(end);
  const TuningSpec e = parse_tuning_spec(text, source("specs/expanded.yaml"));
  EXPECT_FALSE(e.template_table.has_value());
  Architecture a = build_architecture(s), b = build_architecture(e);
  ASSERT_EQ(a.num_parameters(), b.num_parameters());
  for (int i = 0; i < a.num_parameters(); ++i) {
    EXPECT_EQ(a.parameter_ref(i).name, b.parameter_ref(i).name);
    EXPECT_EQ(a.parameter(i).value, b.parameter(i).value);
    EXPECT_EQ(a.parameter(i).tunable, b.parameter(i).tunable);
  }
  const std::vector<std::string> io = {"roll.cmd", "dlon", "heave.cmd"};
  const std::vector<std::string> out = {"phi", "dlon", "hdot"};
  const StateSpace ca = a.closed_loop(1, io, out), cb = b.closed_loop(1, io, out);
  EXPECT_EQ((ca.a() - cb.a()).norm(), 0.0);
  EXPECT_EQ((ca.b() - cb.b()).norm(), 0.0);
  EXPECT_EQ((ca.c() - cb.c()).norm(), 0.0);
}

TEST(GainsFile, RoundTripsExactlyAndAppliesAllOrNothing) {
  const TuningSpec s = load_tuning_spec(spec_path());
  Architecture arch = build_architecture(s);
  // Values with many digits must read back bit for bit.
  const std::vector<int> tun = arch.tunable_parameters();
  for (std::size_t k = 0; k < tun.size(); ++k) {
    arch.set_parameter(tun[k], std::nextafter(0.1 + 0.01 * k, 1.0) / 3.0);
  }
  GainsFile g = gains_from_architecture(arch);
  g.spec_path = s.path;
  g.spec_hash = s.hash;
  g.soft = 0.5;
  g.feasible = true;
  const GainsFile back = parse_gains_file(format_gains_file(g), "<gains>");
  ASSERT_EQ(back.parameters.size(), g.parameters.size());
  for (std::size_t i = 0; i < g.parameters.size(); ++i) {
    EXPECT_EQ(back.parameters[i].first, g.parameters[i].first);
    EXPECT_EQ(back.parameters[i].second, g.parameters[i].second);  // exact
  }
  ASSERT_EQ(back.command_filters.size(), 4u);
  EXPECT_EQ(back.command_filters[2].axis, "yaw");
  EXPECT_EQ(back.command_filters[2].wn_hz, 1.5);
  Architecture fresh = build_architecture(s);
  apply_gains(back, "<gains>", fresh);
  for (int i : tun) EXPECT_EQ(fresh.parameter(i).value, arch.parameter(i).value);

  // Unknown, missing and out-of-range parameters: clear errors, nothing changed.
  Architecture untouched = build_architecture(s);
  const Eigen::VectorXd before = untouched.parameter_values();
  GainsFile typo = back;
  typo.parameters[1].first = "roll.KI";
  std::string msg = error_of([&] { apply_gains(typo, "g.yaml", untouched); });
  // At the line the entry was read from: the second parameter's, in the text.
  const std::string text = format_gains_file(g);
  const auto entry = text.find("\n  " + g.parameters[1].first + ":");
  const int line = 2 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(entry), '\n'));
  EXPECT_EQ(back.parameter_lines.at(1), line);
  EXPECT_NE(msg.find("g.yaml:" + std::to_string(line) +
                     ": parameters.roll.KI: the spec has no parameter 'roll.KI' (did you mean 'roll.kI'?)"),
            std::string::npos)
      << msg;
  GainsFile missing = back;
  missing.parameters.erase(missing.parameters.begin() + 2);
  msg = error_of([&] { apply_gains(missing, "g.yaml", untouched); });
  EXPECT_NE(msg.find("missing tunable parameter(s) " + back.parameters[2].first), std::string::npos) << msg;
  EXPECT_EQ((untouched.parameter_values() - before).norm(), 0.0);
  msg = error_of([&] { parse_gains_file("parameters:\n  roll.kP: .nan\n", "g.yaml"); });
  EXPECT_NE(msg.find("g.yaml:2: parameters.roll.kP"), std::string::npos) << msg;
}

}  // namespace
}  // namespace aerotune

namespace aerotune {
namespace {

// A bare number or `value:` fixes a template gain (dropping the template's
// default bounds); `start:` tunes it.
TEST(TuningSpec, TemplateGainsFixedByValue) {
  std::string text = testing::read(testing::source("specs/r50-inner-loop.yaml"));
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
  };
  replace("kP: {start: 0.3, lower: 0, upper: 10}", "kP: 0.3");
  replace("kI: {start: 0.2, lower: 0, upper: 10}", "kI: {value: 0.2}");
  replace("kD: {start: 0.06, lower: 0, upper: 5}", "kD: {start: 0.06, tunable: false}");
  const TuningSpec s = parse_tuning_spec(text, testing::source("specs/x.yaml"));
  const Architecture arch = build_architecture(s);
  EXPECT_EQ(arch.tunable_parameters().size(), 20u);
  for (const char* name : {"roll.kP", "roll.kI", "roll.kD"}) {
    const Parameter& p = arch.parameter(arch.parameter_index(name));
    EXPECT_FALSE(p.tunable) << name;
  }
  EXPECT_EQ(arch.parameter(arch.parameter_index("roll.kP")).value, 0.3);
  EXPECT_TRUE(arch.parameter(arch.parameter_index("pitch.kP")).tunable);
  // Bounds on a fixed gain are still an error, at its line.
  text = testing::read(testing::source("specs/r50-inner-loop.yaml"));
  replace("kP: {start: 0.3, lower: 0, upper: 10}", "kP: {value: 0.3, lower: 0, upper: 10}");
  EXPECT_NE(testing::error_of([&] { parse_tuning_spec(text, testing::source("specs/x.yaml")); })
                .find("architecture.axes.roll.gains.kP"),
            std::string::npos);
}

}  // namespace
}  // namespace aerotune

namespace aerotune {
namespace {

// analyze's margins and the goals measure on the same frequencies, to the bit.
TEST(TuningSpec, AnalysisAndGoalsShareOneGrid) {
  const TuningSpec& spec = testing::reference_spec();
  const Architecture arch = build_architecture(spec);
  const GoalContext context(arch, spec.goal_context);
  const std::vector<double> analysis = frequency_grid_rad_s(spec);
  ASSERT_EQ(analysis.size(), context.grid_rad_s().size());
  for (std::size_t k = 0; k < analysis.size(); ++k) {
    EXPECT_EQ(analysis[k], context.grid_rad_s()[k]) << "point " << k;
  }
}

}  // namespace
}  // namespace aerotune
