#include "aerotune/goals/loop_gain_goal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "goals/frequency_peaks.hpp"

namespace aerotune {

namespace {

// Where the line from a to b (dB over log f) is 0 dB; a and b on either side.
double crossing_hz(const BoundPoint& a, const BoundPoint& b) {
  if (a.frequency_hz == b.frequency_hz) return a.frequency_hz;
  return a.frequency_hz *
         std::pow(b.frequency_hz / a.frequency_hz, a.gain_db / (a.gain_db - b.gain_db));
}

}  // namespace

double first_fall_through_0db_hz(const BoundProfile& profile) {
  const auto& p = profile.points();
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    if (p[i].gain_db > 0.0 && p[i + 1].gain_db <= 0.0) return crossing_hz(p[i], p[i + 1]);
  }
  return std::numeric_limits<double>::infinity();
}

double last_fall_through_0db_hz(const BoundProfile& profile) {
  const auto& p = profile.points();
  for (std::size_t i = p.size() - 1; i > 0; --i) {
    if (p[i - 1].gain_db >= 0.0 && p[i].gain_db < 0.0) return crossing_hz(p[i - 1], p[i]);
  }
  return 0.0;
}

namespace {

enum class Side { kMin, kMax, kShape };

const char* kind_name(Side side) {
  switch (side) {
    case Side::kMin: return "min_loop_gain";
    case Side::kMax: return "max_loop_gain";
    default: return "loop_shape";
  }
}

class LoopGainGoal final : public Goal {
 public:
  LoopGainGoal(Side side, const LoopGainGoalFields& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? kind_name(side) : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        side_(side),
        config_(config) {
    const std::string& ctx = config.common.location;
    const std::string pre = location_prefix(ctx) + kind_name(side) + ": ";
    points_ = config.points.empty() ? architecture.diagram().analysis_points : config.points;
    if (points_.empty()) throw InputError(pre + "the architecture has no analysis points");
    check_signals(points_, architecture, ctx);
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (std::find(points_.begin(), points_.begin() + i, points_[i]) != points_.begin() + i) {
        throw InputError(fmt::format("{}point '{}' is listed twice", pre, points_[i]));
      }
    }
    if (config.peaks < 1) throw InputError(fmt::format("{}peaks must be >= 1 (got {})", pre, config.peaks));
    if (config.profile.empty()) throw InputError(pre + "needs a bound: [[frequency_hz, gain_db], ...]");
    const std::string bound_ctx = location_prefix(ctx) + kind_name(side) + " bound";
    gain_ = BoundProfile(config.profile, bound_ctx);
    // S's bound is 1/G; T's is G.
    std::vector<BoundPoint> inverse = gain_.points();
    for (BoundPoint& p : inverse) p.gain_db = -p.gain_db;
    inverse_gain_ = BoundProfile(inverse, bound_ctx);
    const auto& pts = gain_.points();
    if (side != Side::kMax && !(pts.front().gain_db > 0.0)) {
      throw InputError(fmt::format("{}the bound starts at {} dB: a minimum loop gain is a gain "
                                   "above 0 dB at low frequency", pre, pts.front().gain_db));
    }
    if (side != Side::kMin && !(pts.back().gain_db < 0.0)) {
      throw InputError(fmt::format("{}the bound ends at {} dB: a maximum loop gain is a gain "
                                   "below 0 dB at high frequency", pre, pts.back().gain_db));
    }
    low_band_hi_ = kTwoPi * first_fall_through_0db_hz(gain_);
    high_band_lo_ = kTwoPi * last_fall_through_0db_hz(gain_);
  }

  std::string kind() const override { return kind_name(side_); }
  int pieces_per_model() const override {
    return config_.peaks * static_cast<int>(points_.size()) * (side_ == Side::kShape ? 2 : 1);
  }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    std::vector<int> channels;
    for (const auto& point : points_) channels.push_back(context.frequency_channel(point, point));
    const int n = static_cast<int>(points_.size());
    // Measure c < n: point c's S side (or its T side for max_loop_gain);
    // c >= n (loop_shape): point c - n's T side.
    const int measures = side_ == Side::kShape ? 2 * n : n;
    goals_detail::evaluate_channels(
        models(), measures, config_.peaks,
        [&](int c, int model, GoalPiece* pieces) {
          const bool t_side = side_ == Side::kMax || c >= n;
          goals_detail::ChannelMeasure measure;
          measure.channel = channels[c % n];
          if (t_side) {
            measure.offset = 1.0;  // |S - 1| = |T|
            measure.profile = &gain_;
            measure.min_rad_s = high_band_lo_;
          } else {
            measure.profile = &inverse_gain_;
            measure.max_rad_s = low_band_hi_;
          }
          return goals_detail::channel_peak_pieces(context, measure, model, config_.peaks,
                                                   gradient, pieces);
        },
        [&](int c) {
          const bool t_side = side_ == Side::kMax || c >= n;
          return fmt::format("{} ({})", points_[c % n], t_side ? "|T|" : "|S|");
        },
        out);
  }

 private:
  Side side_;
  LoopGainGoalFields config_;
  BoundProfile gain_, inverse_gain_;
  std::vector<std::string> points_;
  double low_band_hi_ = 0.0, high_band_lo_ = 0.0;  // rad/s
};

}  // namespace

std::unique_ptr<Goal> make_min_loop_gain_goal(const MinLoopGainGoalConfig& config,
                                              const Architecture& architecture) {
  return std::make_unique<LoopGainGoal>(Side::kMin, config, architecture);
}
std::unique_ptr<Goal> make_max_loop_gain_goal(const MaxLoopGainGoalConfig& config,
                                              const Architecture& architecture) {
  return std::make_unique<LoopGainGoal>(Side::kMax, config, architecture);
}
std::unique_ptr<Goal> make_loop_shape_goal(const LoopShapeGoalConfig& config,
                                           const Architecture& architecture) {
  return std::make_unique<LoopGainGoal>(Side::kShape, config, architecture);
}

}  // namespace aerotune
