#include "goals/vector_gain.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/lti/hinf_norm.hpp"
#include "aerotune/lti/interconnect.hpp"
#include "aerotune/lti/largest_singular_value.hpp"
#include "aerotune/lti/peak_search.hpp"
#include "aerotune/lti/transfer_function.hpp"
#include "goals/pieces.hpp"

namespace aerotune::goals_detail {

namespace {

using Complex = std::complex<double>;

// w(s) I_count as one discrete system (Tustin at ts): `count` copies.
StateSpace weight_copies(const WeightFunction& w, int count, double ts) {
  DiscretizationOptions o;
  o.method = DiscretizationMethod::kTustin;
  const StateSpace one = discretize(transfer_function(w.num, w.den), ts, o);
  StateSpace all = one;
  for (int i = 1; i < count; ++i) all = append(all, one);
  return all;
}

class VectorGainGoal final : public Goal {
 public:
  VectorGainGoal(const GainGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "gain" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config) {
    const std::string pre = location_prefix(config.common.location) + "gain: ";
    if (config.inputs.empty() || config.outputs.empty()) {
      throw InputError(pre + "the vector form needs both inputs and outputs");
    }
    if (!config.pairs.empty() || !config.axes.empty()) {
      throw InputError(pre + "give inputs and outputs, or pairs, or axes: one of them");
    }
    check_signals(config.inputs, architecture, config.common.location);
    check_signals(config.outputs, architecture, config.common.location);
    if (!std::isfinite(config.bound_db)) {
      throw InputError(fmt::format("{}bound_db must be finite dB (got {})", pre, config.bound_db));
    }
    if (config.peaks < 1) throw InputError(fmt::format("{}peaks must be >= 1 (got {})", pre, config.peaks));
    inverse_bound_ = std::pow(10.0, -config.bound_db / 20.0);
    const double ts = architecture.sample_time();
    try {
      if (config.input_weight) {
        in_weight_ = weight_copies(*config.input_weight, static_cast<int>(config.inputs.size()), ts);
        in_scalar_ = weight_copies(*config.input_weight, 1, ts);
      }
      if (config.output_weight) {
        out_weight_ = weight_copies(*config.output_weight, static_cast<int>(config.outputs.size()), ts);
        out_scalar_ = weight_copies(*config.output_weight, 1, ts);
      }
    } catch (const InputError& e) {
      throw InputError(pre + "weight: " + e.what());
    }
    label_ = fmt::format("[{}] -> [{}]", fmt::join(config.inputs, ", "), fmt::join(config.outputs, ", "));
  }

  std::string kind() const override { return "gain"; }
  int pieces_per_model() const override { return config_.peaks; }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    const int handle = context.time_request(config_.inputs, config_.outputs, 1);
    const int np = context.num_tunables();
    const double ts = context.sample_time(), nyquist = kPi / ts;
    out.resize(models().size());
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(config_.peaks);
      const ClosedLoopModel& cl = context.closed_loop(v.model, gradient);
      const std::vector<int>& rows = context.time_outputs(handle);
      const std::vector<int>& cols = context.time_inputs(handle);
      const StateSpace& sys = cl.system;
      Eigen::MatrixXd b(sys.num_states(), cols.size()), c(rows.size(), sys.num_states()),
          d(rows.size(), cols.size());
      for (std::size_t q = 0; q < cols.size(); ++q) b.col(q) = sys.b().col(cols[q]);
      for (std::size_t r = 0; r < rows.size(); ++r) {
        c.row(r) = sys.c().row(rows[r]);
        for (std::size_t q = 0; q < cols.size(); ++q) d(r, q) = sys.d()(rows[r], cols[q]);
      }
      const StateSpace t(sys.a(), b, c, d, ts);
      StateSpace weighted = t;
      if (in_weight_) weighted = series(*in_weight_, weighted);
      if (out_weight_) weighted = series(weighted, *out_weight_);
      const FrequencyResponseEvaluator eval(weighted);
      Eigen::MatrixXcd g;
      const auto f = [&](double w) {
        eval.at_rad_s(w, g);
        return largest_singular_value(g) * inverse_bound_;
      };

      // The grid with 0 Hz and Nyquist; its local peaks, refined.
      std::vector<double> ws;
      ws.push_back(0.0);
      for (double w : context.grid_rad_s()) {
        if (w > 0.0 && w < nyquist) ws.push_back(w);
      }
      ws.push_back(nyquist);
      std::vector<double> vs(ws.size());
      double singular_w = -1.0;  // a frequency where the response is not a number
      for (std::size_t i = 0; i < ws.size() && singular_w < 0.0; ++i) {
        vs[i] = f(ws[i]);
        if (std::isnan(vs[i])) singular_w = ws[i];
      }
      if (singular_w >= 0.0) {  // a singular closed loop: the goal cannot be met here
        set_not_finite(v.pieces[0], np);
        for (int p = 1; p < config_.peaks; ++p) set_inactive(v.pieces[p], np);
        finish_value(v);
        v.frequency_hz = singular_w / kTwoPi;
        v.where = fmt::format("{}: the response is not a number at {:.4g} Hz", label_, v.frequency_hz);
        continue;
      }
      struct Candidate {
        double value, w;
      };
      std::vector<Candidate> candidates;
      const int n = static_cast<int>(ws.size());
      for (int i = 0; i < n; ++i) {
        const bool left = i == 0 || vs[i] > vs[i - 1];
        const bool right = i == n - 1 || vs[i] >= vs[i + 1];
        if (left && right) candidates.push_back({vs[i], ws[i]});
      }
      const auto larger = [](const Candidate& x, const Candidate& y) {
        return x.value > y.value || (x.value == y.value && x.w < y.w);
      };
      std::sort(candidates.begin(), candidates.end(), larger);
      const std::size_t refine = std::min(
          candidates.size(), static_cast<std::size_t>(config_.peaks + context.options().refine_extra));
      candidates.resize(refine);
      std::vector<double> seeds;
      for (Candidate& cand : candidates) {
        const auto it = std::lower_bound(ws.begin(), ws.end(), cand.w);
        const int i = static_cast<int>(it - ws.begin());
        const int i0 = std::max(0, i - 1), i1 = std::min(n - 1, i + 1);
        const std::vector<double> window(ws.begin() + i0, ws.begin() + i1 + 1);
        const FrequencyPeak best = largest_peak(find_peaks(f, window, context.options().peak_search));
        if (std::isfinite(best.value) && best.value >= cand.value) {
          cand.value = best.value;
          cand.w = best.frequency_rad_s;
        }
        seeds.push_back(cand.w);
      }
      // The exact norm; a peak the grid missed becomes the first piece.
      const HinfNorm exact = hinf_norm(weighted, seeds);
      const double exact_w = polish(f, exact.frequency_rad_s, nyquist, context.options().peak_search);
      const double exact_value = f(exact_w);
      std::sort(candidates.begin(), candidates.end(), larger);
      if (candidates.empty() || exact_value > candidates[0].value * (1.0 + 1e-9)) {
        candidates.insert(candidates.begin(), {exact_value, exact_w});
        // A refined candidate on the same peak is dropped.
        for (std::size_t i = 1; i < candidates.size(); ++i) {
          if (std::abs(candidates[i].w - exact_w) <= 1e-4 * std::max(exact_w, 1.0)) {
            candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(i));
            break;
          }
        }
      }
      fill_top_pieces(
          config_.peaks, np, static_cast<int>(candidates.size()), gradient, v.pieces.data(),
          [&](int i) { return candidates[i].value; },
          [&](int i, Eigen::VectorXd& grad) {
            gradient_at(cl, rows, cols, candidates[i].w, ts, grad);
          });
      finish_value(v);
      v.frequency_hz = candidates.empty() ? std::numeric_limits<double>::quiet_NaN()
                                          : candidates[0].w / kTwoPi;
      v.where = fmt::format("{} at {:.4g} Hz", label_, v.frequency_hz);
    }
  }

 private:
  static double polish(const std::function<double(double)>& f, double w, double nyquist,
                       const PeakSearchOptions& options) {
    const double h = std::max(1e-5 * w, 1e-9 * nyquist);
    std::vector<double> window;
    if (w - h > 0.0) window.push_back(w - h);
    window.push_back(w);
    if (w + h < nyquist) window.push_back(w + h);
    if (window.size() < 2) return w;
    const FrequencyPeak best = largest_peak(find_peaks(f, window, options));
    return std::isfinite(best.value) && best.value >= f(w) ? best.frequency_rad_s : w;
  }

  // Weight magnitude |w_in(z)| |w_out(z)| at w.
  double weight_at(double w) const {
    double k = 1.0;
    Eigen::MatrixXcd g;
    if (in_scalar_) {
      FrequencyResponseEvaluator(*in_scalar_).at_rad_s(w, g);
      k *= std::abs(g(0, 0));
    }
    if (out_scalar_) {
      FrequencyResponseEvaluator(*out_scalar_).at_rad_s(w, g);
      k *= std::abs(g(0, 0));
    }
    return k;
  }

  // d (|W| sigma_max(T) / bound) / d tunables at w: Re(u^H dT v) |W| / bound.
  void gradient_at(const ClosedLoopModel& cl, const std::vector<int>& rows,
                   const std::vector<int>& cols, double w, double ts,
                   Eigen::VectorXd& grad) const {
    const StateSpace& sys = cl.system;
    const Eigen::Index n = sys.num_states();
    const Complex z = std::exp(Complex(0.0, w * ts));
    Eigen::MatrixXcd cx(rows.size(), n), xb(n, cols.size()), tz(rows.size(), cols.size());
    Eigen::MatrixXcd x;
    if (n > 0) {
      const Eigen::MatrixXcd zia = z * Eigen::MatrixXcd::Identity(n, n) - sys.a().cast<Complex>();
      x = zia.partialPivLu().inverse();
    }
    for (std::size_t r = 0; r < rows.size(); ++r) {
      cx.row(r) = n > 0 ? (sys.c().row(rows[r]).cast<Complex>() * x).eval() : Eigen::RowVectorXcd();
    }
    for (std::size_t q = 0; q < cols.size(); ++q) {
      xb.col(q) = n > 0 ? (x * sys.b().col(cols[q]).cast<Complex>()).eval() : Eigen::VectorXcd();
    }
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (std::size_t q = 0; q < cols.size(); ++q) {
        tz(r, q) = sys.d()(rows[r], cols[q]) + (n > 0 ? (cx.row(r) * sys.b().col(cols[q]).cast<Complex>())(0) : 0.0);
      }
    }
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(tz, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXcd u = svd.matrixU().col(0), vv = svd.matrixV().col(0);
    const Eigen::RowVectorXcd a = n > 0 ? (u.adjoint() * cx).eval() : Eigen::RowVectorXcd();
    const Eigen::VectorXcd bv = n > 0 ? (xb * vv).eval() : Eigen::VectorXcd();
    const double scale = weight_at(w) * inverse_bound_;
    for (std::size_t j = 0; j < cl.derivatives.derivatives.size(); ++j) {
      const RealizationDerivative& der = cl.derivatives.derivatives[j];
      Complex s = 0.0;
      for (std::size_t r = 0; r < rows.size(); ++r) {
        const Complex ur = std::conj(u(r));
        for (Eigen::Index i = 0; i < n; ++i) {
          const double dc = der.dc(rows[r], i);
          if (dc != 0.0) s += ur * dc * bv(i);
        }
        for (std::size_t q = 0; q < cols.size(); ++q) {
          const double dd = der.dd(rows[r], cols[q]);
          if (dd != 0.0) s += ur * dd * vv(q);
        }
      }
      for (Eigen::Index i = 0; i < n; ++i) {
        for (Eigen::Index k = 0; k < n; ++k) {
          const double da = der.da(i, k);
          if (da != 0.0) s += a(i) * da * bv(k);
        }
        for (std::size_t q = 0; q < cols.size(); ++q) {
          const double db = der.db(i, cols[q]);
          if (db != 0.0) s += a(i) * db * vv(q);
        }
      }
      grad(static_cast<Eigen::Index>(j)) = scale * s.real();
    }
  }

  GainGoalConfig config_;
  double inverse_bound_ = 1.0;
  std::optional<StateSpace> in_weight_, out_weight_, in_scalar_, out_scalar_;
  std::string label_;
};

}  // namespace

std::unique_ptr<Goal> make_vector_gain_goal(const GainGoalConfig& config,
                                            const Architecture& architecture) {
  return std::make_unique<VectorGainGoal>(config, architecture);
}

}  // namespace aerotune::goals_detail
