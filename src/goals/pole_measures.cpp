#include "goals/pole_measures.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "goals/pieces.hpp"

namespace aerotune::goals_detail {

using cd = std::complex<double>;

double measure_value(const PoleMeasureSpec& spec, cd s) {
  switch (spec.measure) {
    case PoleMeasure::kDecay:
      return 1.0 + (s.real() + spec.bound) / spec.scale;
    case PoleMeasure::kDamping: {
      const double mag = std::abs(s);
      const double zeta = mag > 0.0 ? -s.real() / mag : 0.0;
      return 1.0 + (spec.bound - zeta);
    }
    case PoleMeasure::kFrequency:
      return std::abs(s) / spec.bound;
  }
  return 0.0;
}

// d value / d s as the real linear map ds -> Re(conj(g) ds): returns g.
cd measure_gradient(const PoleMeasureSpec& spec, cd s) {
  const double mag = std::abs(s);
  switch (spec.measure) {
    case PoleMeasure::kDecay:
      return cd(1.0 / spec.scale, 0.0);  // d Re s = Re(ds)
    case PoleMeasure::kDamping: {
      if (!(mag > 0.0)) return 0.0;
      // zeta = -Re s / |s|; d|s| = Re(conj(s) ds) / |s|.
      // d value = -d zeta = Re(ds) / |s| - Re s Re(conj(s) ds) / |s|^3.
      return cd(1.0 / mag, 0.0) - s * (s.real() / (mag * mag * mag));
    }
    case PoleMeasure::kFrequency:
      if (!(mag > 0.0)) return 0.0;
      return s / (mag * spec.bound);
  }
  return 0.0;
}

WorstPole pole_pieces(GoalContext& context, int model, const PoleMeasureSpec& spec, int k,
                      bool gradient, GoalPiece* pieces) {
  const int np = context.num_tunables();
  const double ts = context.sample_time();
  const Eigen::VectorXcd& z = context.eigen(model).values;
  struct Candidate {
    double value;
    int index;
    cd s;
  };
  std::vector<Candidate> candidates;
  for (int i = 0; i < z.size(); ++i) {
    // One member of each conjugate pair. A nearly real pair (a double real
    // pole split by rounding) keeps both members, as two real poles would be.
    if (z(i).imag() < -1e-7 * std::max(1.0, std::abs(z(i))) || std::abs(z(i)) < 1e-12) continue;
    const cd s = std::log(z(i)) / ts;
    candidates.push_back({measure_value(spec, s), i, s});
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.value > b.value; });
  WorstPole worst;
  if (!candidates.empty() && k > 0) {
    worst.value = candidates[0].value;
    worst.s = candidates[0].s;
    worst.found = true;
  }
  Eigen::VectorXcd dz;
  fill_top_pieces(
      k, np, static_cast<int>(candidates.size()), gradient, pieces,
      [&](int i) { return candidates[i].value; },
      [&](int i, Eigen::VectorXd& gradient_of_piece) {
        const Candidate& c = candidates[i];
        if (!context.eigenvalue_derivative(model, c.index, dz)) return;
        const cd g = measure_gradient(spec, c.s);
        const cd zi = z(c.index);
        for (int j = 0; j < np; ++j) {
          const cd ds = dz(j) / (zi * ts);
          gradient_of_piece(j) = (std::conj(g) * ds).real();
        }
      });
  return worst;
}

}  // namespace aerotune::goals_detail
