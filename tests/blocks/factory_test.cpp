// The factory: every type constructible from data, overrides applied, and bad
// input reported with the spec's context and a did-you-mean.
#include <gtest/gtest.h>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/blocks/saturation.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

constexpr double kTs = 0.01;

BlockSpec spec(const std::string& type, const std::string& name = "roll.x") {
  BlockSpec s;
  s.type = type;
  s.name = name;
  s.sample_time = kTs;
  s.location = "r50.yaml:42: architecture.blocks[3]";
  return s;
}

std::string error_of(const BlockSpec& s) {
  try {
    make_block(s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Factory, ListsEveryTypeWithItsParameters) {
  const std::vector<std::string> expected = {
      "gain",     "sum",      "integrator",  "delay",      "pid",        "pi",
      "feedforward", "command_filter", "notch", "lag", "lead_lag",   "low_pass",
      "matrix_gain", "tunable_tf",     "tunable_ss", "saturation", "plant"};
  EXPECT_EQ(block_type_names(), expected);
  const BlockTypeInfo& pid = block_type("pid");
  ASSERT_EQ(pid.parameters.size(), 4u);
  EXPECT_EQ(pid.parameters[0].name, "kP");
  EXPECT_EQ(pid.parameters[1].unit, "1/s");
  EXPECT_TRUE(pid.parameters[2].tunable);
  EXPECT_FALSE(pid.parameters[3].tunable);
  EXPECT_EQ(pid.inputs, (std::vector<std::string>{"e_angle", "e_rate", "aw"}));
  EXPECT_EQ(block_type("command_filter").parameters[0].unit, "Hz");
  EXPECT_EQ(block_type("command_filter").outputs, (std::vector<std::string>{"ref", "rate"}));
  EXPECT_EQ(block_type("notch").parameters[0].value, 11.880);
  for (const auto& info : block_types()) {
    EXPECT_FALSE(info.summary.empty()) << info.type;
    EXPECT_FALSE(info.reference.empty()) << info.type;
    for (const auto& p : info.parameters) EXPECT_FALSE(p.description.empty()) << p.name;
  }
  try {
    block_type("nocth");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "did you mean 'notch'")) << e.what();
  }
}

TEST(Factory, DefaultBlocksMatchTheListing) {
  for (const auto& info : block_types()) {
    BlockSpec s = spec(info.type);
    if (info.type == "sum") s.signs = {1.0, -1.0};
    if (info.type == "plant") {
      s.model = StateSpace(Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Ones(1, 1),
                           Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
    }
    const auto block = make_block(s);
    EXPECT_EQ(block->type(), info.type);
    EXPECT_EQ(block->name(), "roll.x");
    ASSERT_EQ(block->parameters().size(), info.parameters.size()) << info.type;
    for (std::size_t i = 0; i < info.parameters.size(); ++i) {
      EXPECT_EQ(block->parameters()[i].name, info.parameters[i].name);
      EXPECT_EQ(block->parameters()[i].value, info.parameters[i].value);
      EXPECT_EQ(block->parameters()[i].unit, info.parameters[i].unit);
    }
    if (info.type != "sum" && info.type != "plant") {
      EXPECT_EQ(channel_names(block->inputs()), info.inputs) << info.type;
      EXPECT_EQ(channel_names(block->outputs()), info.outputs) << info.type;
    }
  }
}

TEST(Factory, AppliesOverrides) {
  BlockSpec s = spec("notch", "pitch.notch");
  s.parameters.push_back({"wz", 8.366, {}, {}, {}, "rad/s", ""});
  s.parameters.push_back({"zz", 0.2032, {}, {}, {}, "", ""});
  const auto notch = make_block(s);
  EXPECT_EQ(notch->parameters()[0].value, 8.366);
  EXPECT_EQ(notch->parameters()[1].value, 0.2032);
  EXPECT_EQ(notch->parameters()[2].value, 30.0);

  BlockSpec p = spec("pid");
  p.parameters.push_back({"kP", 0.3, true, 0.0, 2.0, "", ""});
  p.parameters.push_back({"kD", 0.05, false, {}, {}, "", ""});
  const auto pid = make_block(p);
  EXPECT_EQ(pid->parameters()[0].value, 0.3);
  EXPECT_EQ(pid->parameters()[0].lower, 0.0);
  EXPECT_EQ(pid->parameters()[0].upper, 2.0);
  EXPECT_FALSE(pid->parameters()[2].tunable);

  // lower/upper are checked together, not one at a time.
  BlockSpec sat = spec("saturation");
  sat.parameters.push_back({"lower", 2.0, {}, {}, {}, "", ""});
  sat.parameters.push_back({"upper", 3.0, {}, {}, {}, "", ""});
  EXPECT_EQ(make_block(sat)->parameters()[0].value, 2.0);

  BlockSpec sum = spec("sum");
  sum.input_names = {"ref", "ff"};
  const auto added = make_block(sum);
  Eigen::MatrixXcd g;
  added->frequency_response({1.0, 0.0}, g);
  EXPECT_EQ(g(0, 0), 1.0);  // names without signs: all +1
  EXPECT_EQ(g(0, 1), 1.0);
}

TEST(Factory, UnknownTypeSuggestsTheNearestOne) {
  const std::string m = error_of(spec("fedforward"));
  EXPECT_TRUE(contains(m, "r50.yaml:42: architecture.blocks[3]")) << m;
  EXPECT_TRUE(contains(m, "did you mean 'feedforward'")) << m;
}

TEST(Factory, UnknownParameterSuggestsTheNearestOne) {
  BlockSpec s = spec("pid");
  s.parameters.push_back({"kp", 0.1, {}, {}, {}, "", "r50.yaml:44: architecture.blocks[3].kp"});
  const std::string m = error_of(s);
  EXPECT_TRUE(contains(m, "r50.yaml:44: architecture.blocks[3].kp")) << m;
  EXPECT_TRUE(contains(m, "did you mean 'kP'")) << m;
  BlockSpec d = spec("delay");
  d.parameters.push_back({"k", 1.0, {}, {}, {}, "", ""});
  EXPECT_TRUE(contains(error_of(d), "has no parameters")) << error_of(d);
}

TEST(Factory, ReportsBadValuesUnitsAndBounds) {
  BlockSpec cf = spec("command_filter");
  cf.parameters.push_back({"wn", 1.3, {}, {}, {}, "rad/s", ""});
  EXPECT_TRUE(contains(error_of(cf), "is in 'Hz'")) << error_of(cf);
  cf.parameters[0].unit = "Hz";
  cf.parameters[0].value = -1.0;
  EXPECT_TRUE(contains(error_of(cf), "wn > 0")) << error_of(cf);
  EXPECT_TRUE(contains(error_of(cf), "r50.yaml:42")) << error_of(cf);

  BlockSpec pid = spec("pid");
  pid.parameters.push_back({"kI", 5.0, true, 0.0, 1.0, "", ""});
  EXPECT_TRUE(contains(error_of(pid), "outside its bounds")) << error_of(pid);
  pid.parameters[0] = {"kI", 0.5, true, 1.0, 0.0, "", ""};
  EXPECT_TRUE(contains(error_of(pid), "lower < upper")) << error_of(pid);
  pid.parameters[0] = {"kI", 0.5, false, 0.0, 1.0, "", ""};
  EXPECT_TRUE(contains(error_of(pid), "only when it is tunable")) << error_of(pid);
  pid.parameters[0] = {"kI", 0.5, {}, {}, {}, "", ""};
  pid.parameters.push_back({"kI", 0.7, {}, {}, {}, "", ""});
  EXPECT_TRUE(contains(error_of(pid), "given twice")) << error_of(pid);

  BlockSpec ff = spec("feedforward");  // b is tunable in [-0.999, 0.999] by default
  ff.parameters.push_back({"b", 1.2, {}, {}, {}, "", ""});
  EXPECT_TRUE(contains(error_of(ff), "outside its bounds")) << error_of(ff);

  BlockSpec sat = spec("saturation");
  sat.parameters.push_back({"upper", 0.5, true, 0.0, 1.0, "", ""});
  EXPECT_TRUE(contains(error_of(sat), "cannot be tunable")) << error_of(sat);
  sat.parameters[0] = {"upper", -2.0, {}, {}, {}, "", ""};
  EXPECT_TRUE(contains(error_of(sat), "lower < upper")) << error_of(sat);
}

TEST(Factory, ReportsFieldsTheTypeDoesNotTake) {
  BlockSpec gain = spec("gain");
  gain.signs = {1.0};
  EXPECT_TRUE(contains(error_of(gain), "sum blocks only")) << error_of(gain);
  EXPECT_TRUE(contains(error_of(spec("plant")), "needs a model")) << error_of(spec("plant"));
  BlockSpec sum = spec("sum");
  EXPECT_TRUE(contains(error_of(sum), "at least one input")) << error_of(sum);
  sum.signs = {1.0, 2.0};
  EXPECT_TRUE(contains(error_of(sum), "+1 or -1")) << error_of(sum);
  sum.signs = {1.0, -1.0};
  sum.input_names = {"a"};
  EXPECT_TRUE(contains(error_of(sum), "1 input names for 2 signs")) << error_of(sum);
  sum.input_names = {"a", "a"};
  EXPECT_TRUE(contains(error_of(sum), "repeated")) << error_of(sum);
  BlockSpec bad_ts = spec("gain");
  bad_ts.sample_time = 0.0;
  EXPECT_TRUE(contains(error_of(bad_ts), "sample time")) << error_of(bad_ts);
}

}  // namespace
}  // namespace aerotune
