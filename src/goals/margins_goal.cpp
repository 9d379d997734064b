#include "aerotune/goals/margins_goal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/margins.hpp"
#include "goals/frequency_peaks.hpp"

namespace aerotune {

namespace {

using cd = std::complex<double>;
constexpr double kDbPerNeper = 20.0 / M_LN10;  // dB per unit of ln|L|

class MarginsGoal final : public Goal {
 public:
  MarginsGoal(const MarginsGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "margins" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config) {
    const std::string& ctx = config.common.location;
    points_ = config.points.empty() ? architecture.diagram().analysis_points : config.points;
    if (points_.empty()) {
      throw InputError(location_prefix(ctx) + "margins: the architecture has no analysis points");
    }
    check_signals(points_, architecture, ctx);
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (std::find(points_.begin(), points_.begin() + i, points_[i]) != points_.begin() + i) {
        throw InputError(fmt::format("{}margins: point '{}' is listed twice", location_prefix(ctx),
                                     points_[i]));
      }
    }
    if (config.peaks < 1) {
      throw InputError(
          fmt::format("{}margins: peaks must be >= 1 (got {})", location_prefix(ctx), config.peaks));
    }
    if (!(config.gain_margin_db >= 0.0) || !std::isfinite(config.gain_margin_db)) {
      throw InputError(fmt::format("{}margins: gain_margin_db must be a finite value >= 0 (got {})",
                                   location_prefix(ctx), config.gain_margin_db));
    }
    if (!(config.phase_margin_deg >= 0.0 && config.phase_margin_deg < 180.0)) {
      throw InputError(fmt::format("{}margins: phase_margin_deg must be in [0, 180) (got {})",
                                   location_prefix(ctx), config.phase_margin_deg));
    }
    alpha_ = required_disk_alpha(config.gain_margin_db, config.phase_margin_deg);
    if (config.method == MarginsMethod::kDisk && !(alpha_ < 2.0)) {
      throw InputError(fmt::format(
          "{}margins: {} dB / {} deg needs a disk of size {} >= 2, which no loop has (|S - 1/2| "
          "tends to 1/2 where the loop gain vanishes); ask for less",
          location_prefix(ctx), config.gain_margin_db, config.phase_margin_deg, alpha_));
    }
  }

  std::string kind() const override { return "margins"; }
  int pieces_per_model() const override {
    return config_.peaks * static_cast<int>(points_.size());
  }
  double alpha() const { return alpha_; }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    std::vector<int> channels;
    for (const auto& point : points_) channels.push_back(context.frequency_channel(point, point));
    goals_detail::evaluate_channels(
        models(), static_cast<int>(points_.size()), config_.peaks,
        [&](int c, int model, GoalPiece* pieces) {
          if (config_.method == MarginsMethod::kDisk) {
            goals_detail::ChannelMeasure measure;
            measure.channel = channels[c];
            measure.offset = 0.5;
            measure.scale = alpha_;
            return goals_detail::channel_peak_pieces(context, measure, model, config_.peaks,
                                                     gradient, pieces);
          }
          return classical_pieces(context, channels[c], model, gradient, pieces);
        },
        [&](int c) { return points_[c]; }, out);
  }

 private:
  // One classical-margin term at a crossover: value and the frequency.
  struct Term {
    double value;
    double w;
    bool phase_crossover;  // GM term (else PM term)
    double margin;         // GM (dB) or PM (deg), signed
    bool band_edge;        // w = 0 or Nyquist: the crossover does not move
  };

  goals_detail::ChannelPeaks classical_pieces(GoalContext& context, int channel, int model,
                                              bool gradient, GoalPiece* pieces) const {
    const double ts = context.sample_time();
    const double nyquist = kPi / ts;
    const int np = context.num_tunables();
    const auto loop = [&](double w) -> cd {
      const cd s = context.value_at(channel, model, w);
      const cd l = 1.0 / s - 1.0;
      if (!std::isfinite(l.real()) || !std::isfinite(l.imag())) {
        return cd(std::numeric_limits<double>::infinity(), 0.0);
      }
      return l;
    };
    const ClassicalMargins margins =
        compute_classical_margins(loop, context.grid_rad_s(), ts, LoopMarginOptions{});
    std::vector<Term> terms;
    const auto is_edge = [&](double w) { return w == 0.0 || std::abs(w - nyquist) <= 1e-12 * nyquist; };
    if (config_.gain_margin_db > 0.0) {
      for (const PhaseCrossover& c : margins.phase_crossovers) {
        const double gm = c.gain_margin_db;
        terms.push_back({config_.gain_margin_db / std::max(std::abs(gm), 1e-9), c.frequency_rad_s,
                         true, gm, is_edge(c.frequency_rad_s)});
      }
    }
    if (config_.phase_margin_deg > 0.0) {
      for (const GainCrossover& c : margins.gain_crossovers) {
        const double pm = c.phase_margin_deg;
        terms.push_back({config_.phase_margin_deg / std::max(std::abs(pm), 1e-9), c.frequency_rad_s,
                         false, pm, is_edge(c.frequency_rad_s)});
      }
    }
    std::sort(terms.begin(), terms.end(), [](const Term& a, const Term& b) {
      return a.value > b.value || (a.value == b.value && a.w < b.w);
    });
    goals_detail::ChannelPeaks peaks;
    if (!terms.empty() && config_.peaks > 0) {
      peaks.peak_value = terms[0].value;
      peaks.peak_rad_s = terms[0].w;
    }
    goals_detail::fill_top_pieces(
        config_.peaks, np, static_cast<int>(terms.size()), gradient, pieces,
        [&](int i) { return terms[i].value; },
        [&](int i, Eigen::VectorXd& g) { crossover_gradient(context, channel, model, terms[i], g); });
    return peaks;
  }

  // d term / d p. With l = log L: l_p = L_p / L, L_p = -S_p / S^2; the
  // crossover moves as dw/dp = -Re l_p / Re l_w (|L| = 1) or -Im l_p / Im l_w
  // (Im l = -pi); then PM' = Im l_p + Im l_w w' (rad), GM' = -(Re l_p + Re l_w w') (neper).
  void crossover_gradient(GoalContext& context, int channel, int model, const Term& t,
                          Eigen::VectorXd& grad) const {
    const int np = context.num_tunables();
    cd s;
    Eigen::VectorXcd ds_all;
    context.derivatives_at(channel, model, t.w, s, ds_all);
    const cd l = 1.0 / s - 1.0;
    cd lw = 0.0;  // d log L / dw
    if (!t.band_edge) {
      const double h = 1e-6 * t.w;
      const cd sp = context.value_at(channel, model, t.w + h);
      const cd sm = context.value_at(channel, model, t.w - h);
      lw = ((1.0 / sp - 1.0) - (1.0 / sm - 1.0)) / (2.0 * h) / l;
    }
    for (int j = 0; j < np; ++j) {
      const cd ds = ds_all(j);
      const cd lp = -ds / (s * s) / l;
      double dmargin;
      if (t.phase_crossover) {
        const double dw = (t.band_edge || lw.imag() == 0.0) ? 0.0 : -lp.imag() / lw.imag();
        dmargin = -kDbPerNeper * (lp.real() + lw.real() * dw);
      } else {
        const double dw = (t.band_edge || lw.real() == 0.0) ? 0.0 : -lp.real() / lw.real();
        dmargin = kRadToDeg * (lp.imag() + lw.imag() * dw);
      }
      const double required = t.phase_crossover ? config_.gain_margin_db : config_.phase_margin_deg;
      const double m = t.margin;
      if (std::abs(m) < 1e-9) continue;
      grad(j) = -required * (m > 0 ? 1.0 : -1.0) / (m * m) * dmargin;
    }
  }

  MarginsGoalConfig config_;
  std::vector<std::string> points_;
  double alpha_ = 0.0;
};

}  // namespace

std::unique_ptr<Goal> make_margins_goal(const MarginsGoalConfig& config,
                                        const Architecture& architecture) {
  return std::make_unique<MarginsGoal>(config, architecture);
}

}  // namespace aerotune
