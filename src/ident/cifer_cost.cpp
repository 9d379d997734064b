#include "aerotune/ident/cifer_cost.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

// 20 / ln 10: d(20 log10 |G|) = this * Re(dG / G).
constexpr double kDbPerNeper = 20.0 / 2.302585092994045684;

std::string pair_name(const MeasuredResponse& r) { return fmt::format("pair '{} -> {}'", r.input, r.output); }

}  // namespace

void CiferWeights::validate() const {
  if (!(magnitude >= 0.0) || !std::isfinite(magnitude)) {
    throw InputError(fmt::format("magnitude weight: {} is not a finite number >= 0", magnitude));
  }
  if (!(phase >= 0.0) || !std::isfinite(phase)) {
    throw InputError(fmt::format("phase weight: {} is not a finite number >= 0", phase));
  }
  if (magnitude + phase == 0.0) throw InputError("magnitude and phase weights: both are 0");
  if (!(scale > 0.0) || !std::isfinite(scale)) throw InputError(fmt::format("cost scale: {} is not positive", scale));
}

double coherence_weight(double coherence) {
  const double w = 1.58 * (1.0 - std::exp(-coherence));
  return w * w;
}

CiferCost::CiferCost(const FitModel& model, const std::vector<MeasuredResponse>& data, const CiferWeights& weights)
    : evaluator_(model, model.free_parameters()) {
  weights.validate();
  if (data.empty()) throw InputError("fit: no input-output pair to fit");
  std::set<std::pair<int, int>> seen;
  std::map<double, std::vector<Point>> by_frequency;
  const double pairs = static_cast<double>(data.size());
  for (const MeasuredResponse& r : data) {
    CiferPair pair;
    pair.input = r.input;
    pair.output = r.output;
    try {
      pair.input_index = model.input_index(r.input);
      pair.output_index = model.output_index(r.output);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: {}", pair_name(r), e.what()));
    }
    if (!seen.insert({pair.input_index, pair.output_index}).second) {
      throw InputError(fmt::format("{}: given twice", pair_name(r)));
    }
    const std::size_t n = r.hz.size();
    if (r.mag_db.size() != n || r.phase_deg.size() != n || r.coherence.size() != n) {
      throw InputError(fmt::format("{}: {} frequencies but {} magnitudes, {} phases, {} coherences", pair_name(r), n,
                                   r.mag_db.size(), r.phase_deg.size(), r.coherence.size()));
    }
    if (!(r.from_hz >= 0.0) || !(r.to_hz >= r.from_hz)) {
      throw InputError(fmt::format("{}: the range [{}, {}] Hz is empty", pair_name(r), r.from_hz, r.to_hz));
    }
    std::vector<std::size_t> used;
    for (std::size_t k = 0; k < n; ++k) {
      const double c = r.coherence[k];
      if (std::isfinite(c) && (c < 0.0 || c > 1.0)) {
        throw InputError(fmt::format("{}: coherence {} at {} Hz is not in [0, 1]", pair_name(r), c, r.hz[k]));
      }
      if (std::isfinite(r.hz[k]) && r.hz[k] > 0.0 && r.hz[k] >= r.from_hz && r.hz[k] <= r.to_hz &&
          std::isfinite(r.mag_db[k]) && std::isfinite(r.phase_deg[k]) && std::isfinite(c)) {
        used.push_back(k);
      }
    }
    if (used.empty()) {
      throw InputError(fmt::format("{}: no data to fit between {} and {} Hz ({} points given, none in range with a "
                                   "finite magnitude, phase and coherence)",
                                   pair_name(r), r.from_hz, r.to_hz, n));
    }
    pair.points = static_cast<int>(used.size());
    pair.first_residual = num_residuals_;
    const double share = weights.scale / (static_cast<double>(used.size()) * pairs);
    for (std::size_t i = 0; i < used.size(); ++i) {
      const std::size_t k = used[i];
      Point p;
      p.pair = static_cast<int>(pairs_.size());
      p.residual = num_residuals_ + 2 * static_cast<int>(i);
      p.mag_db = r.mag_db[k];
      p.phase_deg = r.phase_deg[k];
      const double w = share * coherence_weight(r.coherence[k]);
      p.magnitude_scale = std::sqrt(w * weights.magnitude);
      p.phase_scale = std::sqrt(w * weights.phase);
      by_frequency[kTwoPi * r.hz[k]].push_back(p);
    }
    num_residuals_ += 2 * pair.points;
    pairs_.push_back(pair);
  }
  for (auto& [w, points] : by_frequency) {
    frequencies_rad_s_.push_back(w);
    points_at_.push_back(std::move(points));
  }
}

bool CiferCost::evaluate(const Eigen::VectorXd& values, Eigen::VectorXd& residuals, Eigen::MatrixXd* jacobian) {
  const std::vector<int>& free = evaluator_.parameters();
  try {
    evaluator_.set_values(values);
  } catch (const NumericalError&) {
    return false;  // a matrix entry not finite at these values
  }
  residuals.resize(num_residuals_);
  if (jacobian != nullptr) jacobian->setZero(num_residuals_, static_cast<Eigen::Index>(free.size()));
  for (std::size_t f = 0; f < frequencies_rad_s_.size(); ++f) {
    if (!evaluator_.at_rad_s(frequencies_rad_s_[f], response_, jacobian != nullptr)) return false;
    for (const Point& p : points_at_[f]) {
      const CiferPair& pair = pairs_[p.pair];
      const std::complex<double> g = response_.g(pair.output_index, pair.input_index);
      const double magnitude = std::abs(g);
      if (!(magnitude > 0.0) || !std::isfinite(magnitude)) return false;
      const double mag_db = 20.0 * std::log10(magnitude);
      const double phase_deg = kRadToDeg * std::arg(g);
      residuals[p.residual] = p.magnitude_scale * (mag_db - p.mag_db);
      residuals[p.residual + 1] = p.phase_scale * std::remainder(phase_deg - p.phase_deg, 360.0);
      if (jacobian != nullptr) {
        for (std::size_t i = 0; i < free.size(); ++i) {
          const std::complex<double> ratio = response_.dg[i](pair.output_index, pair.input_index) / g;
          (*jacobian)(p.residual, static_cast<Eigen::Index>(i)) = p.magnitude_scale * kDbPerNeper * ratio.real();
          (*jacobian)(p.residual + 1, static_cast<Eigen::Index>(i)) = p.phase_scale * kRadToDeg * ratio.imag();
        }
      }
    }
  }
  return true;
}

std::vector<double> CiferCost::pair_costs(const Eigen::VectorXd& residuals) const {
  std::vector<double> costs;
  const double pairs = static_cast<double>(pairs_.size());
  for (const CiferPair& p : pairs_) {
    // sum r^2 over the pair is J_p / P.
    costs.push_back(pairs * residuals.segment(p.first_residual, 2 * p.points).squaredNorm());
  }
  return costs;
}

}  // namespace aerotune
