#include "aerotune/sim/hybrid_simulation.hpp"

#include <cvode/cvode.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>

#include "aerotune/blocks/pi.hpp"
#include "aerotune/blocks/pid.hpp"
#include "aerotune/blocks/plant.hpp"
#include "aerotune/blocks/saturation.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/sim/discrete_controller.hpp"

namespace aerotune {

void HybridSimulationOptions::validate() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw InputError(
          fmt::format("simulation option {} must be positive and finite, got {}", name, v));
    }
  };
  positive(rtol, "rtol");
  positive(atol, "atol");
  positive(divergence_limit, "divergence_limit");
  if (points_per_sample < 1) {
    throw InputError(
        fmt::format("simulation option points_per_sample must be >= 1, got {}", points_per_sample));
  }
  if (!(duration >= 0.0) || !std::isfinite(duration)) {
    throw InputError(
        fmt::format("simulation option duration must be >= 0 s and finite, got {}", duration));
  }
  for (std::size_t i = 0; i < actuator_rate_limit.size(); ++i) {
    if (!(actuator_rate_limit[i] > 0.0)) {
      throw InputError(
          fmt::format("simulation option actuator_rate_limit[{}] must be positive (or inf), got {}",
                      i, actuator_rate_limit[i]));
    }
  }
  if (max_steps_per_sample < 1) {
    throw InputError(fmt::format("simulation option max_steps_per_sample must be >= 1, got {}",
                                 max_steps_per_sample));
  }
}

int HybridSimulationResult::num_samples() const {
  return t.size() == 0 ? 0 : static_cast<int>((t.size() - 1) / points_per_sample) + 1;
}

Eigen::MatrixXd HybridSimulationResult::at_samples(const Eigen::MatrixXd& m) const {
  Eigen::MatrixXd out(num_samples(), m.cols());
  for (int k = 0; k < out.rows(); ++k)
    out.row(k) = m.row(static_cast<Eigen::Index>(k) * points_per_sample);
  return out;
}

namespace {

// The plant ODE x' = A x + B u with u held; read by the C callbacks.
struct PlantOde {
  const Eigen::MatrixXd* a = nullptr;
  const Eigen::MatrixXd* b = nullptr;
  Eigen::VectorXd bu;  // B u for the held u, set once per sample
};

// C callbacks: no exception may cross them, so they only do Eigen products
// on preallocated storage and return -1 (unrecoverable) on anything odd.
extern "C" int plant_rhs(realtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  auto* ode = static_cast<PlantOde*>(user_data);
  const Eigen::Index n = ode->a->rows();
  if (N_VGetLength_Serial(y) != n) return -1;
  Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), n);
  Eigen::Map<Eigen::VectorXd> dx(N_VGetArrayPointer(ydot), n);
  dx.noalias() = (*ode->a) * x;
  dx += ode->bu;
  return 0;
}

extern "C" int plant_jac(realtype /*t*/, N_Vector /*y*/, N_Vector /*fy*/, SUNMatrix jac,
                         void* user_data, N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
  auto* ode = static_cast<PlantOde*>(user_data);
  const Eigen::Index n = ode->a->rows();
  if (SUNDenseMatrix_Rows(jac) != n || SUNDenseMatrix_Columns(jac) != n) return -1;
  // Dense SUNMatrix data is column-major, like Eigen's default.
  Eigen::Map<Eigen::MatrixXd>(SUNDenseMatrix_Data(jac), n, n) = *ode->a;
  return 0;
}

// Owns the CVODE objects; frees them in reverse order of creation.
class Cvode {
 public:
  Cvode(PlantOde* ode, const HybridSimulationOptions& options) {
    const sunindextype n = static_cast<sunindextype>(ode->a->rows());
    check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create");
    y_ = N_VNew_Serial(n, ctx_);
    if (y_ == nullptr) fail("N_VNew_Serial");
    N_VConst(0.0, y_);
    // BDF with an exact dense Jacobian: rotor and actuator modes make the
    // plant stiff.
    mem_ = CVodeCreate(CV_BDF, ctx_);
    if (mem_ == nullptr) fail("CVodeCreate");
    check(CVodeInit(mem_, plant_rhs, 0.0, y_), "CVodeInit");
    check(CVodeSStolerances(mem_, options.rtol, options.atol), "CVodeSStolerances");
    check(CVodeSetUserData(mem_, ode), "CVodeSetUserData");
    mat_ = SUNDenseMatrix(n, n, ctx_);
    if (mat_ == nullptr) fail("SUNDenseMatrix");
    ls_ = SUNLinSol_Dense(y_, mat_, ctx_);
    if (ls_ == nullptr) fail("SUNLinSol_Dense");
    check(CVodeSetLinearSolver(mem_, ls_, mat_), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(mem_, plant_jac), "CVodeSetJacFn");
    check(CVodeSetMaxNumSteps(mem_, options.max_steps_per_sample), "CVodeSetMaxNumSteps");
  }
  ~Cvode() {
    if (mem_ != nullptr) CVodeFree(&mem_);
    if (ls_ != nullptr) SUNLinSolFree(ls_);
    if (mat_ != nullptr) SUNMatDestroy(mat_);
    if (y_ != nullptr) N_VDestroy(y_);
    if (ctx_ != nullptr) SUNContext_Free(&ctx_);
  }
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  Eigen::Map<Eigen::VectorXd> state() {
    return {N_VGetArrayPointer(y_), static_cast<Eigen::Index>(N_VGetLength_Serial(y_))};
  }
  // Restart at t0 from the current state (u has just jumped).
  void restart(double t0, double t_stop) {
    check(CVodeReInit(mem_, t0, y_), "CVodeReInit");
    check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime");
  }
  // Advance the state to t_out; "" on success, else CVODE's reason.
  std::string advance(double t_out) {
    realtype t_reached = 0.0;
    const int flag = CVode(mem_, t_out, y_, &t_reached, CV_NORMAL);
    if (flag < 0) {
      return fmt::format("CVODE failed at t = {} s (target {} s): {}", t_reached, t_out,
                         CVodeGetReturnFlagName(flag));
    }
    return {};
  }
  long steps() const {
    long n = 0;
    CVodeGetNumSteps(mem_, &n);
    return n;
  }

 private:
  static void check(int flag, const char* what) {
    if (flag < 0)
      throw NumericalError(fmt::format("CVODE setup failed: {} returned {}", what, flag));
  }
  static void fail(const char* what) {
    throw NumericalError(fmt::format("CVODE setup failed: {} returned null", what));
  }
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr;
  void* mem_ = nullptr;
  SUNMatrix mat_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
};

}  // namespace

HybridSimulationResult simulate_hybrid(const Architecture& arch, int model,
                                       const Eigen::MatrixXd& exogenous,
                                       const HybridSimulationOptions& options) {
  options.validate();
  if (model < 0 || model >= arch.num_models()) {
    throw InputError(fmt::format("model index {} out of range (architecture has {} models)", model,
                                 arch.num_models()));
  }
  const Diagram& d = arch.diagram();
  if (exogenous.cols() != static_cast<Eigen::Index>(d.inputs.size())) {
    throw InputError(
        fmt::format("exogenous input sequence has {} columns, the diagram has {} inputs",
                    exogenous.cols(), d.inputs.size()));
  }
  if (!options.actuator_rate_limit.empty() &&
      options.actuator_rate_limit.size() != d.plant_inputs.size()) {
    throw InputError(
        fmt::format("actuator_rate_limit has {} entries, the diagram has {} plant inputs",
                    options.actuator_rate_limit.size(), d.plant_inputs.size()));
  }
  const auto* plant_block = dynamic_cast<const PlantBlock*>(&arch.plant(model));
  if (plant_block == nullptr) {
    throw InputError(
        fmt::format("model '{}': the plant is not a plant block", arch.model_name(model)));
  }
  const StateSpace& plant = plant_block->model();
  const double ts = arch.sample_time();
  const Eigen::Index samples =
      options.duration > 0.0
          ? static_cast<Eigen::Index>(std::floor(options.duration / ts + 1e-9)) + 1
          : exogenous.rows();
  const int per = options.points_per_sample;
  const Eigen::Index rows = samples == 0 ? 0 : (samples - 1) * per + 1;

  DiscreteController ctrl(arch);
  const auto& in_ch = arch.plant_input_channels(model);
  const auto& out_ch = arch.plant_output_channels(model);
  // The controller reads its measurements at t_k, before it computes the
  // command of the sample: a measurement with direct feedthrough from a
  // plant input would need that command first.
  std::vector<char> read(arch.num_signals(), 0);
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    for (int s : arch.block_input_signals(static_cast<int>(b))) {
      if (s >= 0) read[s] = 1;
    }
  }
  for (std::size_t k = 0; k < out_ch.size(); ++k) {
    if (!read[arch.plant_output_signals()[k]]) continue;
    for (int i : in_ch) {
      if (plant.d()(out_ch[k], i) != 0.0) {
        throw InputError(fmt::format(
            "model '{}': the measured output '{}' depends on input '{}' at the same instant "
            "(D != 0); the controller cannot be stepped ahead of the plant",
            arch.model_name(model), plant.outputs()[out_ch[k]].name, plant.inputs()[i].name));
      }
    }
  }

  HybridSimulationResult r;
  r.points_per_sample = per;
  r.sample_time = ts;
  r.exogenous_names = d.inputs;
  r.output_names = channel_names(plant.outputs());
  r.actuator_names = d.plant_inputs;
  std::vector<int> sat_inputs, integ_blocks;
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const Block& blk = *d.blocks[b].block;
    if (dynamic_cast<const SaturationBlock*>(&blk) != nullptr) {
      sat_inputs.push_back(ctrl.blocks()[b].in[0]);
      r.command_names.push_back(arch.signal_name(sat_inputs.back()));
    }
    if (dynamic_cast<const PidBlock*>(&blk) != nullptr ||
        dynamic_cast<const PiBlock*>(&blk) != nullptr) {
      integ_blocks.push_back(static_cast<int>(b));
      for (const auto& s : blk.realization().states())
        r.integrator_names.push_back(blk.name() + "." + s.name);
    }
  }
  std::vector<int> recorded;
  for (const auto& name : options.record_signals) recorded.push_back(arch.signal_index(name));
  r.signal_names = options.record_signals;
  r.t.resize(rows);
  r.exogenous.resize(rows, d.inputs.size());
  r.outputs.resize(rows, plant.num_outputs());
  r.commands.resize(rows, sat_inputs.size());
  r.actuators.resize(rows, d.plant_inputs.size());
  r.integrators.resize(rows, r.integrator_names.size());
  r.signals.resize(rows, recorded.size());
  if (rows == 0) return r;

  PlantOde ode;
  ode.a = &plant.a();
  ode.b = &plant.b();
  ode.bu = Eigen::VectorXd::Zero(plant.num_states());
  const bool continuous = !plant.is_discrete() && plant.num_states() > 0;
  std::unique_ptr<Cvode> cvode;
  Eigen::VectorXd x_discrete = Eigen::VectorXd::Zero(plant.num_states());
  if (continuous) cvode = std::make_unique<Cvode>(&ode, options);
  const auto state = [&]() -> Eigen::VectorXd {
    return continuous ? Eigen::VectorXd(cvode->state()) : x_discrete;
  };

  Eigen::VectorXd exo = Eigen::VectorXd::Zero(d.inputs.size());
  Eigen::VectorXd meas(out_ch.size()), act(in_ch.size()),
      applied = Eigen::VectorXd::Zero(in_ch.size());
  Eigen::VectorXd u_full = Eigen::VectorXd::Zero(plant.num_inputs());
  Eigen::VectorXd integ(r.integrator_names.size());
  // The plant advanced to t; false when the closed loop has diverged there
  // (the run then ends), a NumericalError for a CVODE failure of a
  // moderate state.
  const auto advance_to = [&](double t) {
    std::string failure;
    if (continuous) {
      failure = cvode->advance(t);
    } else if (plant.num_states() > 0) {
      x_discrete = plant.a() * x_discrete + ode.bu;
    }
    const Eigen::VectorXd x = state();
    const double size = x.size() == 0 ? 0.0 : x.cwiseAbs().maxCoeff();
    const bool finite = x.allFinite();
    if (failure.empty() && finite && size <= options.divergence_limit) return true;
    if (!failure.empty() && finite && size <= options.divergence_limit * 1e-6) {
      throw NumericalError(failure);
    }
    r.diverged = true;
    r.diverged_at_s = t;
    r.divergence_note =
        !failure.empty() ? fmt::format("the closed loop diverges: {} with a state of {:.3g}",
                                       failure, size)
        : finite ? fmt::format("the closed loop diverges: a plant state reached {:.3g} at t = {} s "
                               "(limit {:.3g})",
                               size, t, options.divergence_limit)
                 : fmt::format("the closed loop diverges: a plant state is not finite at t = {} s",
                               t);
    return false;
  };
  Eigen::Index filled = 0;  // rows written
  for (Eigen::Index k = 0; k < samples && !r.diverged; ++k) {
    const double tk = static_cast<double>(k) * ts;
    if (exogenous.rows() > 0) exo = exogenous.row(std::min(k, exogenous.rows() - 1)).transpose();
    const Eigen::VectorXd x = state();
    // D u uses the held input of the previous sample, which is the plant's
    // input up to t_k; the controller requires D = 0 on its measurements.
    const Eigen::VectorXd y_meas = plant.c() * x + plant.d() * u_full;
    for (std::size_t j = 0; j < out_ch.size(); ++j) meas(j) = y_meas(out_ch[j]);
    Eigen::Index col = 0;
    for (int b : integ_blocks) {
      const auto& xb = ctrl.blocks()[b].x;
      integ.segment(col, xb.size()) = xb;
      col += xb.size();
    }
    ctrl.step(exo, meas, act);
    // An integrator winding up without bound (a saturated loop that has
    // lost its axis) diverges as surely as the plant.
    double ctrl_size = act.size() == 0 ? 0.0 : act.cwiseAbs().maxCoeff();
    bool ctrl_finite = act.allFinite();
    for (const auto& block : ctrl.blocks()) {
      if (block.x.size() == 0) continue;
      ctrl_finite = ctrl_finite && block.x.allFinite();
      ctrl_size = std::max(ctrl_size, block.x.cwiseAbs().maxCoeff());
    }
    if (!ctrl_finite || !(ctrl_size <= options.divergence_limit)) {
      r.diverged = true;
      r.diverged_at_s = tk;
      r.divergence_note =
          ctrl_finite ? fmt::format("the closed loop diverges: a controller state or command "
                                    "reached {:.3g} at t = {} s (limit {:.3g})",
                                    ctrl_size, tk, options.divergence_limit)
                      : fmt::format("the closed loop diverges: a controller state or command is "
                                    "not finite at t = {} s",
                                    tk);
      break;
    }
    for (Eigen::Index i = 0; i < act.size(); ++i) {
      double u = act(i);
      if (!options.actuator_rate_limit.empty()) {
        const double du = options.actuator_rate_limit[i] * ts;
        u = std::clamp(u, applied(i) - du, applied(i) + du);
      }
      applied(i) = u;
      u_full(in_ch[i]) = u;
    }
    ode.bu.noalias() = plant.b() * u_full;
    // Rows of this sample interval (only the sample row for the last sample).
    const int n_rows = k + 1 < samples ? per : 1;
    const Eigen::Index row0 = k * per;
    if (continuous && k + 1 < samples) cvode->restart(tk, tk + ts);
    for (int j = 0; j < n_rows; ++j) {
      const Eigen::Index row = row0 + j;
      const double t = tk + ts * j / per;
      if (j > 0 && continuous && !advance_to(t)) break;
      r.t(row) = t;
      r.outputs.row(row) = (plant.c() * state() + plant.d() * u_full).transpose();
      r.exogenous.row(row) = exo.transpose();
      for (std::size_t s = 0; s < sat_inputs.size(); ++s)
        r.commands(row, s) = ctrl.signals()(sat_inputs[s]);
      r.actuators.row(row) = applied.transpose();
      r.integrators.row(row) = integ.transpose();
      for (std::size_t s = 0; s < recorded.size(); ++s)
        r.signals(row, s) = ctrl.signals()(recorded[s]);
      filled = row + 1;
    }
    if (k + 1 < samples && !r.diverged) {
      const bool ok = advance_to(tk + ts);
      if (continuous) r.cvode_steps += cvode->steps();  // CVodeReInit resets the count
      if (!ok) break;
    }
  }
  if (r.diverged) {  // the rows before the divergence, whole samples only
    const Eigen::Index keep = filled == 0 ? 0 : (filled - 1) / per * per + 1;
    r.t.conservativeResize(keep);
    r.exogenous.conservativeResize(keep, Eigen::NoChange);
    r.outputs.conservativeResize(keep, Eigen::NoChange);
    r.commands.conservativeResize(keep, Eigen::NoChange);
    r.actuators.conservativeResize(keep, Eigen::NoChange);
    r.integrators.conservativeResize(keep, Eigen::NoChange);
    r.signals.conservativeResize(keep, Eigen::NoChange);
  }
  return r;
}

}  // namespace aerotune
