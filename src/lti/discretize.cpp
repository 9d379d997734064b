#include "aerotune/core/constants.hpp"
#include "aerotune/lti/discretize.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/state_blocks.hpp"

namespace aerotune {

const char* to_string(DiscretizationMethod method) {
  switch (method) {
    case DiscretizationMethod::kZeroOrderHold:
      return "zoh";
    case DiscretizationMethod::kTustin:
      return "tustin";
  }
  return "unknown";
}

namespace {


// exp([[A B];[0 0]] Ts) = [[Ad Bd];[0 I]]: exact for inputs held over each
// sample. Of one decoupled block (its rows of B).
void zero_order_hold_block(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double ts,
                           Eigen::MatrixXd& ad, Eigen::MatrixXd& bd) {
  const Eigen::Index n = a.rows(), m = b.cols();
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = a * ts;
  augmented.topRightCorner(n, m) = b * ts;
  const Eigen::MatrixXd e = augmented.exp();
  ad = e.topLeftCorner(n, n);
  bd = e.topRightCorner(n, m);
}

StateSpace zero_order_hold(const StateSpace& sys, double ts) {
  const int n = sys.num_states();
  const int m = sys.num_inputs();
  if (n == 0) {
    return StateSpace(sys.a(), sys.b(), sys.c(), sys.d(), ts, sys.states(), sys.inputs(),
                      sys.outputs());
  }
  // A block diagonal in its decoupled blocks has exp(A Ts) block diagonal
  // in them too: each block's exponential alone, O(sum of their cubes).
  const StateBlocks blocks = decoupled_blocks(sys.a());
  Eigen::MatrixXd ad, bd;
  if (blocks.size() == 1) {
    zero_order_hold_block(sys.a(), sys.b(), ts, ad, bd);
  } else {
    ad = Eigen::MatrixXd::Zero(n, n);
    bd = Eigen::MatrixXd::Zero(n, m);
    Eigen::MatrixXd block_ad, block_bd;
    for (const std::vector<int>& states : blocks) {
      zero_order_hold_block(sys.a()(states, states), sys.b()(states, Eigen::all), ts, block_ad,
                            block_bd);
      ad(states, states) = block_ad;
      bd(states, Eigen::all) = block_bd;
    }
  }
  return StateSpace(ad, bd, sys.c(), sys.d(), ts, sys.states(), sys.inputs(), sys.outputs());
}

// s = c (z-1)/(z+1). With k = 1/c and M = I - k A this is the realisation of
// scipy.signal.cont2discrete(..., 'bilinear') with dt = 2k:
//   Ad = M^-1 (I + k A), Bd = 2k M^-1 B, Cd = C M^-1, Dd = D + k C M^-1 B.
StateSpace tustin(const StateSpace& sys, double ts, double prewarp_rad_s) {
  const int n = sys.num_states();
  if (n == 0) {
    return StateSpace(sys.a(), sys.b(), sys.c(), sys.d(), ts, sys.states(), sys.inputs(),
                      sys.outputs());
  }
  const double k =
      prewarp_rad_s > 0.0 ? std::tan(prewarp_rad_s * ts / 2.0) / prewarp_rad_s : ts / 2.0;
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd m = identity - k * sys.a();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(m);
  const double rcond = lu.rcond();
  if (!(rcond > 1e3 * Eigen::NumTraits<double>::epsilon())) {
    throw NumericalError(fmt::format(
        "Tustin discretisation: A has an eigenvalue at (or too near) s = {} rad/s, where the "
        "bilinear map is singular (reciprocal condition number {:.3g})",
        1.0 / k, rcond));
  }
  const Eigen::MatrixXd ad = lu.solve(identity + k * sys.a());
  const Eigen::MatrixXd m_inv_b = lu.solve(sys.b());
  const Eigen::MatrixXd cd =
      m.transpose().partialPivLu().solve(sys.c().transpose()).transpose();
  const Eigen::MatrixXd dd = sys.d() + k * sys.c() * m_inv_b;
  return StateSpace(ad, 2.0 * k * m_inv_b, cd, dd, ts, sys.states(), sys.inputs(), sys.outputs());
}

// "<input>.delay<K>" -> K, or 0 when `name` is not a delay state of `input`.
int delay_lag(const std::string& name, const std::string& input) {
  const std::string prefix = input + ".delay";
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return 0;
  int lag = 0;
  for (std::size_t i = prefix.size(); i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9' || lag > 100000000) return 0;
    lag = lag * 10 + (name[i] - '0');
  }
  return lag;
}

}  // namespace

StateSpace discretize(const StateSpace& sys, double ts, const DiscretizationOptions& options) {
  if (sys.is_discrete()) {
    throw InputError(fmt::format("discretize: the system is already discrete (Ts = {} s)",
                                 sys.sample_time()));
  }
  if (!std::isfinite(ts) || ts <= 0.0) {
    throw InputError(fmt::format("discretize: sample time {} s must be finite and > 0", ts));
  }
  if (!std::isfinite(options.prewarp_rad_s) || options.prewarp_rad_s < 0.0) {
    throw InputError(fmt::format("discretize: prewarp_rad_s = {} must be finite and >= 0",
                                 options.prewarp_rad_s));
  }
  if (options.input_delay_samples < 0) {
    throw InputError(fmt::format("discretize: input_delay_samples = {} must be >= 0",
                                 options.input_delay_samples));
  }
  StateSpace result;
  switch (options.method) {
    case DiscretizationMethod::kZeroOrderHold:
      if (options.prewarp_rad_s != 0.0) {
        throw InputError(fmt::format(
            "discretize: prewarp_rad_s = {} applies to Tustin only, not to zero-order hold",
            options.prewarp_rad_s));
      }
      result = zero_order_hold(sys, ts);
      break;
    case DiscretizationMethod::kTustin: {
      const double nyquist = kPi / ts;
      if (options.prewarp_rad_s >= nyquist) {
        throw InputError(fmt::format(
            "discretize: prewarp_rad_s = {} must be below the Nyquist frequency pi/Ts = {} rad/s",
            options.prewarp_rad_s, nyquist));
      }
      result = tustin(sys, ts, options.prewarp_rad_s);
      break;
    }
    default:
      throw InputError("discretize: unknown discretisation method");
  }
  if (options.input_delay_samples > 0) result = add_input_delay(result, options.input_delay_samples);
  return result;
}

StateSpace add_input_delay(const StateSpace& sys, int samples) {
  if (!sys.is_discrete()) {
    throw InputError("add_input_delay: the system is continuous; whole-sample delays need a "
                     "discrete system (discretize it first)");
  }
  if (samples < 0) {
    throw InputError(fmt::format("add_input_delay: samples = {} must be >= 0", samples));
  }
  if (samples == 0) return sys;
  const int n = sys.num_states();
  const int m = sys.num_inputs();
  const int p = sys.num_outputs();
  const int total = n + m * samples;
  // State n + i*samples + (j-1) holds u_i[k-j]; the plant is driven by lag `samples`.
  auto index = [&](int input, int lag) { return n + input * samples + (lag - 1); };
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(total, total);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(total, m);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(p, total);
  const Eigen::MatrixXd d = Eigen::MatrixXd::Zero(p, m);
  a.topLeftCorner(n, n) = sys.a();
  c.leftCols(n) = sys.c();
  for (int i = 0; i < m; ++i) {
    const int oldest = index(i, samples);
    a.block(0, oldest, n, 1) = sys.b().col(i);
    c.col(oldest) = sys.d().col(i);
    b(index(i, 1), i) = 1.0;
    for (int lag = 2; lag <= samples; ++lag) a(index(i, lag), index(i, lag - 1)) = 1.0;
  }
  // Delay states from an earlier call hold older samples now: keep their names
  // saying how old ("<input>.delayK" -> "<input>.delay(K + samples)").
  Channels states = sys.states();
  for (auto& state : states) {
    for (const auto& input : sys.inputs()) {
      const int lag = delay_lag(state.name, input.name);
      if (lag > 0) {
        state.name = fmt::format("{}.delay{}", input.name, lag + samples);
        break;
      }
    }
  }
  for (const auto& input : sys.inputs()) {
    for (int lag = 1; lag <= samples; ++lag) {
      states.push_back({fmt::format("{}.delay{}", input.name, lag), input.unit});
    }
  }
  return StateSpace(a, b, c, d, sys.sample_time(), states, sys.inputs(), sys.outputs());
}

}  // namespace aerotune
