#include "aerotune/blocks/pid.hpp"

#include <fmt/format.h>

#include <cmath>

#include "blocks/integrating_controller.hpp"
#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
enum { kKp, kKi, kKd, kKaw, kFilter };

const char* form_name(PidOptions::Form f) { return f == PidOptions::Form::kErrors ? "errors" : "two_dof"; }
const char* filter_name(PidOptions::Filter f) {
  switch (f) {
    case PidOptions::Filter::kNone: return "none";
    case PidOptions::Filter::kTf: return "Tf";
    case PidOptions::Filter::kN: return "N";
  }
  return "";
}
}  // namespace

const std::vector<BlockOptionInfo>& PidOptions::info() {
  static const std::vector<BlockOptionInfo> options = {
      {"form", "errors", {"errors", "two_dof"},
       "errors: inputs e_angle, e_rate, aw (kD on the rate error); two_dof: inputs r, y, aw "
       "with set-point weights b, c"},
      {"derivative_filter", "none", {"none", "Tf", "N"},
       "first-order derivative filter, as its time constant Tf (s) or N = 1/Tf (rad/s)"},
      {"derivative_on", "error", {"error", "measurement"},
       "two_dof: the derivative acts on c r - y (error) or on -y (measurement, c = 0)"},
      {"integrator", "forward_euler", integration_method_names(),
       "discretisation of the integral: Ts/(z-1), Ts z/(z-1) or (Ts/2)(z+1)/(z-1)"},
      {"derivative", "backward_euler", integration_method_names(),
       "discretisation of the derivative and its filter: s -> 1/F(z)"},
  };
  return options;
}

PidOptions PidOptions::parse(const BlockOptions& given) {
  given.check(info());
  PidOptions o;
  o.form = given.choice("form", {"errors", "two_dof"}, "errors") == "errors" ? Form::kErrors
                                                                               : Form::kTwoDof;
  const std::string filter = given.choice("derivative_filter", {"none", "Tf", "N"}, "none");
  o.derivative_filter = filter == "Tf" ? Filter::kTf : filter == "N" ? Filter::kN : Filter::kNone;
  const std::string on = given.choice("derivative_on", {"error", "measurement"}, "error");
  if (given.has("derivative_on") && o.form != Form::kTwoDof) {
    given.fail("derivative_on", "applies to form two_dof only (the errors form has its derivative "
                                "on the rate error it is given)");
  }
  o.derivative_on_measurement = on == "measurement";
  o.integrator = integration_method(
      given.choice("integrator", integration_method_names(), "forward_euler"));
  o.derivative = integration_method(
      given.choice("derivative", integration_method_names(), "backward_euler"));
  if (given.has("derivative") && !o.has_filter_state()) {
    given.fail("derivative", "has nothing to discretise: the errors form without a derivative "
                             "filter uses e_rate as it is (set derivative_filter)");
  }
  return o;
}

OptionValues PidOptions::values() const {
  const PidOptions d;
  OptionValues v;
  if (form != d.form) v.emplace_back("form", form_name(form));
  if (derivative_filter != d.derivative_filter) v.emplace_back("derivative_filter", filter_name(derivative_filter));
  if (derivative_on_measurement) v.emplace_back("derivative_on", "measurement");
  if (integrator != d.integrator) v.emplace_back("integrator", to_string(integrator));
  if (derivative != d.derivative) v.emplace_back("derivative", to_string(derivative));
  return v;
}

std::vector<Parameter> PidBlock::default_parameters(const PidOptions& o) {
  const bool two = o.form == PidOptions::Form::kTwoDof;
  std::vector<Parameter> p = {
      {"kP", 0.0, true, -1e300, 1e300, "", two ? "proportional gain on b r - y" : "proportional gain on e_angle"},
      {"kI", 0.0, true, -1e300, 1e300, "1/s", two ? "integral gain on r - y" : "integral gain on e_angle"},
      {"kD", 0.0, true, -1e300, 1e300, "s", two ? "derivative gain" : "gain on the rate error e_rate"},
      {"kaw", 10.0, false, -1e300, 1e300, "1/s",
       "back-calculation anti-windup gain on aw (1/tracking time constant)"},
  };
  if (o.derivative_filter == PidOptions::Filter::kTf) {
    p.push_back({"Tf", 0.01, false, 0.0, 1e300, "s", "derivative filter time constant: 1/(Tf s + 1)"});
  } else if (o.derivative_filter == PidOptions::Filter::kN) {
    p.push_back({"N", 100.0, false, 0.0, 1e300, "rad/s", "derivative filter bandwidth N = 1/Tf"});
  }
  if (two) {
    p.push_back({"b", 1.0, false, -1e300, 1e300, "", "set-point weight of the proportional term"});
    if (!o.derivative_on_measurement) {
      p.push_back({"c", 1.0, false, -1e300, 1e300, "", "set-point weight of the derivative term"});
    }
  }
  return p;
}

Channels PidBlock::default_inputs(const PidOptions& o) {
  if (o.form == PidOptions::Form::kTwoDof) return {{"r", ""}, {"y", ""}, {"aw", ""}};
  return {{"e_angle", ""}, {"e_rate", ""}, {"aw", ""}};
}
Channels PidBlock::default_outputs() { return {{"u", ""}}; }

PidBlock::PidBlock(std::string name, double sample_time, std::vector<Parameter> parameters,
                   PidOptions options)
    : Block(std::move(name), sample_time, default_inputs(options), default_outputs(),
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(options),
                                              kType)),
      options_(options) {
  rebuild();
}

StateSpace PidBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  const double ts = sample_time();
  const double kp = value(kKp), ki = value(kKi), kd = value(kKd), kaw = value(kKaw);
  const std::string problem = blocks_detail::antiwindup_problem(kaw, ts);
  require(problem.empty(), problem);
  const PidOptions& o = options_;
  const bool two = o.form == PidOptions::Form::kTwoDof;
  if (!two && o.derivative_filter == PidOptions::Filter::kNone &&
      o.integrator == IntegrationMethod::kForwardEuler) {
    // The default form: exactly the shared integrating controller.
    blocks_detail::IntegratingGains g;
    g.kp = kp;
    g.ki = ki;
    g.kaw = kaw;
    g.has_rate = true;
    g.kd = kd;
    g.kp_index = kKp;
    g.ki_index = kKi;
    g.kd_index = kKd;
    g.kaw_index = kKaw;
    return blocks_detail::integrating_controller(g, ts, inputs(), outputs(), derivatives);
  }

  // Filter time constant and its derivative with respect to its parameter.
  double tf = 0.0, dtf = 0.0;
  const bool has_filter = o.derivative_filter != PidOptions::Filter::kNone;
  if (o.derivative_filter == PidOptions::Filter::kTf) {
    tf = value(kFilter);
    require(tf >= 0.0, fmt::format("Tf = {} s violates Tf >= 0", tf));
    dtf = 1.0;
  } else if (o.derivative_filter == PidOptions::Filter::kN) {
    const double n = value(kFilter);
    require(n > 0.0, fmt::format("N = {} rad/s violates N > 0", n));
    tf = 1.0 / n;
    dtf = -1.0 / (n * n);
  }
  const int i_b = has_filter ? kFilter + 1 : kFilter;  // b, then c
  const double b = two ? value(i_b) : 1.0;
  const bool has_c = two && !o.derivative_on_measurement;
  const double c = has_c ? value(i_b + 1) : 0.0;

  const double alpha_i = integration_alpha(o.integrator);
  const bool has_xd = o.has_filter_state();
  // Derivative (filter) discretisation: Tf + F_D(z) = (g z - g p)/(z - 1).
  const double alpha = integration_alpha(o.derivative);
  const double g = tf + alpha * ts;
  const double p = has_xd ? (tf - (1.0 - alpha) * ts) / g : 0.0;
  if (has_xd) {
    require(g > 0.0 && std::abs(p) < 1.0,
            fmt::format("the derivative filter's discrete pole {} (Tf = {} s, {} at Ts = {} s) must "
                        "lie inside the unit circle: {}",
                        p, tf, to_string(o.derivative), ts,
                        o.derivative == IntegrationMethod::kBackwardEuler
                            ? "Tf >= 0"
                            : o.derivative == IntegrationMethod::kTustin ? "Tf > 0"
                                                                         : "Tf > Ts/2"));
  }
  const double dg = dtf, dp = dtf * ts / (g * g);

  const int n = has_xd ? 2 : 1;
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n), bm = Eigen::MatrixXd::Zero(n, 3),
                  cm = Eigen::MatrixXd::Zero(1, n), d = Eigen::MatrixXd::Zero(1, 3);
  auto zero = [&](RealizationDerivative& r) {
    r.da = Eigen::MatrixXd::Zero(n, n);
    r.db = Eigen::MatrixXd::Zero(n, 3);
    r.dc = Eigen::MatrixXd::Zero(1, n);
    r.dd = Eigen::MatrixXd::Zero(1, 3);
  };
  for (auto& r : derivatives) zero(r);
  RealizationDerivative &dkp = derivatives[kKp], &dki = derivatives[kKi], &dkd = derivatives[kKd],
                        &dkaw = derivatives[kKaw];
  // Integrator: xI += Ts (kI e + kaw aw); u += xI + kI Ts alpha_I e.
  cm(0, 0) = 1.0;
  bm(0, 2) = ts * kaw;
  dkaw.db(0, 2) = ts;
  const double e_sign[2] = {1.0, two ? -1.0 : 0.0};  // e = r - y, or e_angle
  for (int j = 0; j < 2; ++j) {
    if (e_sign[j] == 0.0) continue;
    bm(0, j) = e_sign[j] * ts * ki;
    dki.db(0, j) = e_sign[j] * ts;
    d(0, j) = e_sign[j] * ki * ts * alpha_i;
    dki.dd(0, j) = e_sign[j] * ts * alpha_i;
  }
  // Proportional: kP e_angle, or kP (b r - y).
  const double p_sign[2] = {two ? b : 1.0, two ? -1.0 : 0.0};
  for (int j = 0; j < 2; ++j) {
    d(0, j) += kp * p_sign[j];
    dkp.dd(0, j) = p_sign[j];
  }
  if (two) derivatives[i_b].dd(0, 0) = kp;
  if (!has_xd) {
    d(0, 1) += kd;  // errors form, no filter: kD e_rate
    dkd.dd(0, 1) = 1.0;
  } else {
    a(1, 1) = p;
    const auto set_filter_derivative = [&](RealizationDerivative& r) { r.da(1, 1) = dp; };
    if (two) {
      // D(z) = (1/g)(z - 1)/(z - p): xD += (p - 1) xD + (c r - y) ... as
      // x[k+1] = p x + w, out = ((p - 1) x + w)/g, w = c r - y.
      bm(1, 0) = c;
      bm(1, 1) = -1.0;
      const double cd = (p - 1.0) / g;
      cm(0, 1) = kd * cd;
      d(0, 0) += kd * c / g;
      d(0, 1) += -kd / g;
      dkd.dc(0, 1) = cd;
      dkd.dd(0, 0) = c / g;
      dkd.dd(0, 1) = -1.0 / g;
      if (has_c) {
        RealizationDerivative& dc = derivatives[i_b + 1];
        dc.db(1, 0) = 1.0;
        dc.dd(0, 0) = kd / g;
      }
      if (has_filter) {
        RealizationDerivative& df = derivatives[kFilter];
        set_filter_derivative(df);
        df.dc(0, 1) = kd * (dp * g - (p - 1.0) * dg) / (g * g);
        df.dd(0, 0) = -kd * c * dg / (g * g);
        df.dd(0, 1) = kd * dg / (g * g);
      }
    } else {
      // L(z) = F_D/(Tf + F_D) = (Ts/g)(alpha z + 1 - alpha)/(z - p) on e_rate.
      bm(1, 1) = 1.0;
      const double q = alpha * p + 1.0 - alpha;
      const double cd = ts * q / g, dd = ts * alpha / g;
      cm(0, 1) = kd * cd;
      d(0, 1) += kd * dd;
      dkd.dc(0, 1) = cd;
      dkd.dd(0, 1) = dd;
      RealizationDerivative& df = derivatives[kFilter];
      set_filter_derivative(df);
      df.dc(0, 1) = kd * ts * (alpha * dp * g - q * dg) / (g * g);
      df.dd(0, 1) = -kd * ts * alpha * dg / (g * g);
    }
  }
  Channels states = {{"xI", ""}};
  if (has_xd) states.push_back({"xD", ""});
  return StateSpace(a, bm, cm, d, ts, states, inputs(), outputs());
}

}  // namespace aerotune
