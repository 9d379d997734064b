// The Yamaha R-50 hover model (docs/reference/r50-hover-model.md: rigid
// body, rotor and stabiliser-bar flapping, yaw damper; g = 32.2 ft/s^2) as
// a term model with its published derivatives as parameters, every one
// free except Lw and Mw (0 in the source) and Kr (the yaw gyro's state has
// no scale of its own: only Nrfb Kr is determined), plus a delay on the
// collective: 36 free parameters. Outputs u v p q phi theta w r.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "ident/term_model.hpp"

namespace aerotune::testing {

inline TermModel r50_term_model() {
  TermModel t;
  t.states = 13;  // u v p q phi theta a b w r rfb c d
  enum { u, v, p, q, phi, theta, a, b, w, r, rfb, c, d };
  t.inputs = {"dlat", "dlon", "dped", "dcol"};
  enum { dlat, dlon, dped, dcol };
  t.outputs = {"u", "v", "p", "q", "phi", "theta", "w", "r"};
  const std::vector<std::pair<const char*, double>> values = {
      {"Xu", -0.05046}, {"Xa", -32.2},    {"Yv", -0.1539},  {"Yb", 32.2},     {"Lu", -0.1437},  {"Lv", 0.1432},
      {"Lb", 166.1},    {"Lw", 0.0},      {"Mu", -0.05611}, {"Mv", -0.0585},  {"Ma", 82.57},    {"Mw", 0.0},
      {"tau_f", 0.04631}, {"tau_s", 0.3415}, {"Ab", -0.1892}, {"Ac", 0.6439}, {"Ba", 0.3681},   {"Bd", 0.7103},
      {"Za", -9.748},   {"Zb", -131.2},   {"Zw", -0.6141},  {"Zr", 0.9303},   {"Nv", 0.30313},  {"Np", -3.525},
      {"Nw", 0.8568},   {"Nr", -4.129},   {"Nrfb", -33.07}, {"Kr", 2.163},    {"Krfb", -8.258}, {"Alat", 0.03127},
      {"Alon", -0.1004}, {"Blat", 0.1398}, {"Blon", 0.0138}, {"Zcol", -45.84}, {"Nped", 33.07},  {"Ncol", -3.329},
      {"Clon", -0.2587}, {"Dlat", 0.2731}, {"tau_col", 0.04}};
  for (const auto& [name, value] : values) t.parameters.push_back({name, value});
  auto k = [&t](const char* name) { return t.parameter(name); };
  t.parameters[k("Lw")].free = false;
  t.parameters[k("Mw")].free = false;
  t.parameters[k("Kr")].free = false;
  t.parameters[k("tau_f")].lower = 1e-3;
  t.parameters[k("tau_s")].lower = 1e-3;
  const double g = 32.2;
  const int tf = k("tau_f"), ts = k("tau_s");
  auto add = [&t](char m, int row, int col, double coef, int num, int den = -1) {
    t.terms.push_back({m, row, col, coef, num, den});
  };
  add('A', u, u, 1, k("Xu"));
  add('A', u, theta, -g, -1);
  add('A', u, a, 1, k("Xa"));
  add('A', v, v, 1, k("Yv"));
  add('A', v, phi, g, -1);
  add('A', v, b, 1, k("Yb"));
  add('A', p, u, 1, k("Lu"));
  add('A', p, v, 1, k("Lv"));
  add('A', p, b, 1, k("Lb"));
  add('A', p, w, 1, k("Lw"));
  add('A', q, u, 1, k("Mu"));
  add('A', q, v, 1, k("Mv"));
  add('A', q, a, 1, k("Ma"));
  add('A', q, w, 1, k("Mw"));
  add('A', phi, p, 1, -1);
  add('A', theta, q, 1, -1);
  add('A', a, q, -1, -1);
  add('A', a, a, -1, -1, tf);
  add('A', a, b, 1, k("Ab"), tf);
  add('A', a, c, 1, k("Ac"), tf);
  add('B', a, dlat, 1, k("Alat"), tf);
  add('B', a, dlon, 1, k("Alon"), tf);
  add('A', b, p, -1, -1);
  add('A', b, a, 1, k("Ba"), tf);
  add('A', b, b, -1, -1, tf);
  add('A', b, d, 1, k("Bd"), tf);
  add('B', b, dlat, 1, k("Blat"), tf);
  add('B', b, dlon, 1, k("Blon"), tf);
  add('A', w, a, 1, k("Za"));
  add('A', w, b, 1, k("Zb"));
  add('A', w, w, 1, k("Zw"));
  add('A', w, r, 1, k("Zr"));
  add('B', w, dcol, 1, k("Zcol"));
  add('A', r, v, 1, k("Nv"));
  add('A', r, p, 1, k("Np"));
  add('A', r, w, 1, k("Nw"));
  add('A', r, r, 1, k("Nr"));
  add('A', r, rfb, 1, k("Nrfb"));
  add('B', r, dped, 1, k("Nped"));
  add('B', r, dcol, 1, k("Ncol"));
  add('A', rfb, r, 1, k("Kr"));
  add('A', rfb, rfb, 1, k("Krfb"));
  add('A', c, q, -1, -1);
  add('A', c, c, -1, -1, ts);
  add('B', c, dlon, 1, k("Clon"), ts);
  add('A', d, p, -1, -1);
  add('A', d, d, -1, -1, ts);
  add('B', d, dlat, 1, k("Dlat"), ts);
  const std::vector<int> outputs = {u, v, p, q, phi, theta, w, r};
  for (std::size_t i = 0; i < outputs.size(); ++i) add('C', static_cast<int>(i), outputs[i], 1, -1);
  t.input_delays = {-1, -1, -1, k("tau_col")};
  return t;
}

// The on-axis and main coupling pairs (input, output); the velocity
// responses are fitted at low frequency only (r50_fit_band_hz), where they
// are the translational dynamics and not the lightly damped zeros near the
// rotor-body modes.
inline std::vector<std::pair<std::string, std::string>> r50_pairs() {
  return {{"dlat", "p"},   {"dlon", "q"},     {"dped", "r"}, {"dcol", "w"}, {"dlat", "phi"}, {"dlon", "theta"},
          {"dlat", "v"},   {"dlon", "u"},     {"dlat", "q"}, {"dlon", "p"}, {"dcol", "r"},   {"dlat", "r"}};
}

// The band a pair is fitted over (Hz): the velocities 0.03-1, the rest 0.1-5.
inline std::pair<double, double> r50_fit_band_hz(const std::string& output) {
  return output == "u" || output == "v" ? std::make_pair(0.03, 1.0) : std::make_pair(0.1, 5.0);
}

}  // namespace aerotune::testing
