#include "aerotune/sim/discrete_controller.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "aerotune/blocks/saturation.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {

DiscreteController::DiscreteController(const Architecture& arch) : ts_(arch.sample_time()) {
  const Diagram& d = arch.diagram();
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const Block& blk = *d.blocks[b].block;
    const StateSpace& r = blk.realization();
    BlockData data;
    data.a = r.a();
    data.b = r.b();
    data.c = r.c();
    data.d = r.d();
    data.in = arch.block_input_signals(static_cast<int>(b));
    data.out = arch.block_output_signals(static_cast<int>(b));
    data.x = Eigen::VectorXd::Zero(r.num_states());
    data.x_next = data.x;
    data.u = Eigen::VectorXd::Zero(r.num_inputs());
    if (const auto* sat = dynamic_cast<const SaturationBlock*>(&blk)) {
      data.saturation = true;
      data.lower = sat->lower();
      data.upper = sat->upper();
    }
    blocks_.push_back(std::move(data));
  }
  for (const auto& port : arch.time_order()) {
    if (port.block != Architecture::kPlantNode) order_.push_back(port);
  }
  for (const auto& name : d.inputs) exogenous_signals_.push_back(arch.signal_index(name));
  measurement_signals_ = arch.plant_output_signals();
  actuator_signals_ = arch.plant_input_signals();
  signals_ = Eigen::VectorXd::Zero(arch.num_signals());
}

void DiscreteController::reset() {
  for (auto& b : blocks_) b.x.setZero();
  signals_.setZero();
}

void DiscreteController::step(const Eigen::Ref<const Eigen::VectorXd>& exogenous,
                              const Eigen::Ref<const Eigen::VectorXd>& measurements,
                              Eigen::Ref<Eigen::VectorXd> actuators) {
  for (std::size_t k = 0; k < exogenous_signals_.size(); ++k) signals_(exogenous_signals_[k]) = exogenous(k);
  for (std::size_t k = 0; k < measurement_signals_.size(); ++k) {
    signals_(measurement_signals_[k]) = measurements(k);
  }
  // Outputs of the sample, in feedthrough order.
  for (const auto& port : order_) {
    BlockData& b = blocks_[port.block];
    const int s = b.out[port.port];
    if (b.saturation) {
      // Nonlinear map: out = clamp(in), excess = out - in.
      const double in = signals_(b.in[0]);
      const double sat = std::clamp(in, b.lower, b.upper);
      if (s >= 0) signals_(s) = port.port == 0 ? sat : sat - in;
      continue;
    }
    if (s < 0) continue;
    double y = 0.0;
    for (Eigen::Index t = 0; t < b.x.size(); ++t) y += b.c(port.port, t) * b.x(t);
    for (std::size_t i = 0; i < b.in.size(); ++i) y += b.d(port.port, i) * signals_(b.in[i]);
    signals_(s) = y;
  }
  // State updates, once every signal of the sample is known.
  for (auto& b : blocks_) {
    if (b.x.size() == 0) continue;
    for (std::size_t i = 0; i < b.in.size(); ++i) b.u(i) = signals_(b.in[i]);
    b.x_next.noalias() = b.a * b.x;
    b.x_next.noalias() += b.b * b.u;
    b.x.swap(b.x_next);
  }
  for (std::size_t k = 0; k < actuator_signals_.size(); ++k) actuators(k) = signals_(actuator_signals_[k]);
}

Eigen::VectorXd DiscreteController::state() const {
  Eigen::Index n = 0;
  for (const auto& b : blocks_) n += b.x.size();
  Eigen::VectorXd x(n);
  n = 0;
  for (const auto& b : blocks_) {
    x.segment(n, b.x.size()) = b.x;
    n += b.x.size();
  }
  return x;
}

void DiscreteController::set_state(const Eigen::VectorXd& x) {
  Eigen::Index n = 0;
  for (const auto& b : blocks_) n += b.x.size();
  if (x.size() != n) {
    throw InputError(fmt::format("controller state has {} entries, expected {}", x.size(), n));
  }
  n = 0;
  for (auto& b : blocks_) {
    b.x = x.segment(n, b.x.size());
    n += b.x.size();
  }
}

}  // namespace aerotune
