// Time-domain closed loop of an architecture.
//
// Each signal is written as a row of coefficients over the sources
// [x; v]: every state of every block (diagram order, then the plant) and
// every requested input v. Going through the blocks in feedthrough order,
// a block's outputs are C_b x_b + D_b (rows of its inputs), and its next
// state A_b x_b + B_b (rows of its inputs). Collecting the rows gives the
// closed-loop (A, B, C, D) directly. Derivatives follow the same sweep in
// forward mode. An algebraic loop through the plant's direct feedthrough
// (Architecture::algebraic_loops) is one step of the sweep: its signals'
// rows solve (I - D_loop) rows = (the rest of their rows).
#include <fmt/format.h>

#include <limits>
#include <utility>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

struct Node {
  const Block* block;
  const std::vector<int>* in_signals;   // signal per input port of `block` (-1: not driven)
  const std::vector<int>* out_signals;  // signal per output port (-1: unused)
  int state_offset;
};

// Rows over the sources, stored row by row: the sweep's operations are row
// updates (row += k row), contiguous and vectorised in this layout.
using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One algebraic loop (a range of the time order solved together): the
// signals of its ports and the factorisation of I - coupling, where
// coupling(a, b) is the direct feedthrough from member b's signal to member
// a's.
struct LoopSystem {
  std::vector<int> signals;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;

  // False when I - coupling is singular to working precision: the loop
  // then has no unique solution (an ill-posed interconnection).
  bool factorise(const Eigen::MatrixXd& coupling) {
    const int size = static_cast<int>(coupling.rows());
    lu.compute(Eigen::MatrixXd::Identity(size, size) - coupling);
    const double rcond = lu.rcond();
    return rcond > 1e3 * std::numeric_limits<double>::epsilon();
  }
  // The members' rows of `r`, each holding its right-hand side, replaced by
  // the solution.
  void solve(Rows& r) const {
    Eigen::MatrixXd x(signals.size(), r.cols());
    for (std::size_t a = 0; a < signals.size(); ++a) x.row(a) = r.row(signals[a]);
    x = lu.solve(x);
    for (std::size_t a = 0; a < signals.size(); ++a) r.row(signals[a]) = x.row(a);
  }
};

// Plant ports map through channel lists; build per-port signal lists.
struct PlantPorts {
  std::vector<int> in, out;
};

}  // namespace

StateSpace Architecture::closed_loop(int model, const std::vector<std::string>& inputs,
                                     const std::vector<std::string>& outputs,
                                     ClosedLoopDerivatives* derivatives) const {
  if (model < 0 || model >= num_models()) {
    throw InputError(fmt::format("closed loop: model index {} out of range", model));
  }
  const Diagram& d = diagram();
  const int nb = static_cast<int>(d.blocks.size());
  const Block& plant_block = plant(model);

  // Plant port -> signal.
  PlantPorts pp;
  pp.in.assign(plant_block.inputs().size(), -1);
  pp.out.assign(plant_block.outputs().size(), -1);
  for (std::size_t k = 0; k < plant_input_signals().size(); ++k) {
    pp.in[plant_input_channels(model)[k]] = plant_input_signals()[k];
  }
  for (std::size_t k = 0; k < plant_output_signals().size(); ++k) {
    pp.out[plant_output_channels(model)[k]] = plant_output_signals()[k];
  }

  std::vector<Node> nodes(nb + 1);
  int n = 0;
  for (int b = 0; b < nb; ++b) {
    nodes[b] = {d.blocks[b].block.get(), &block_input_signals(b), &block_output_signals(b), n};
    n += d.blocks[b].block->num_states();
  }
  nodes[nb] = {&plant_block, &pp.in, &pp.out, n};
  n += plant_block.num_states();

  const int ni = static_cast<int>(inputs.size());
  const int width = n + ni;
  const int ns = num_signals();
  std::vector<int> injection(ns, -1);  // source column of the input injected at each signal
  for (int k = 0; k < ni; ++k) {
    const int s = signal_index(inputs[k]);
    if (injection[s] >= 0) {
      throw InputError(fmt::format("closed loop: input '{}' named twice", inputs[k]));
    }
    injection[s] = n + k;
  }
  std::vector<int> measured;
  for (const auto& name : outputs) measured.push_back(signal_index(name));

  // Signal rows and next-state rows.
  Rows rows = Rows::Zero(ns, width);
  Rows next = Rows::Zero(n, width);
  for (int s = 0; s < ns; ++s) {
    if (is_exogenous(s) && injection[s] >= 0) rows(s, injection[s]) = 1.0;
  }

  // One sweep over the blocks. Value pass (base == nullptr): rows of the
  // signals and next states. Derivative pass for a parameter of block
  // `param_block`: d(row) = [own] (dC x + dD base(in)) + D d(row(in)), and the
  // same for the next state with (dA, dB) and B.
  //
  // A derivative pass touches only what lies downstream of the parameter's
  // block (`hot` signals and states; the rest of its rows stay zero) and
  // lists the rows it wrote in `written`, so the next pass clears only those.
  std::vector<char> hot(ns, 0);
  std::vector<int> written_rows, written_states;

  const std::vector<std::pair<int, int>>& loops = algebraic_loops();
  std::vector<LoopSystem> loop_systems(loops.size());
  const auto port_signal = [&](const OutputPort& port) {
    if (port.block == kPlantNode) return pp.out[plant_output_channels(model)[port.port]];
    return block_output_signals(port.block)[port.port];
  };
  for (std::size_t l = 0; l < loops.size(); ++l) {
    for (int q = loops[l].first; q < loops[l].second; ++q) {
      loop_systems[l].signals.push_back(port_signal(time_order()[q]));
    }
  }
  std::vector<int> slot(ns, -1);  // member index of a signal in the loop being solved
  Eigen::MatrixXd coupling;
  const auto factorise = [&](LoopSystem& system, int begin, int end) {
    if (system.factorise(coupling)) return;
    std::string path;
    for (int q = begin; q < end; ++q) {
      path += (q > begin ? ", " : "") + signal_name(system.signals[q - begin]);
    }
    throw NumericalError(fmt::format(
        "closed loop of model '{}': the algebraic loop through the plant's direct feedthrough "
        "(signals {}) has no unique solution at these parameter values: I - D around it is "
        "singular",
        model_name(model), path));
  };
  const auto sweep = [&](Rows& r, Rows& x_next, const Rows* base,
                         int param_block, const RealizationDerivative* der) {
    const bool value_pass = (base == nullptr);
    if (!value_pass) {
      for (int s : written_rows) {
        r.row(s).setZero();
        hot[s] = 0;
      }
      for (int t : written_states) x_next.row(t).setZero();
      written_rows.clear();
      written_states.clear();
    }
    // Whether a derivative pass reaches `port`: its own block, or an input
    // already changed that enters through a nonzero D.
    const auto reached = [&](const OutputPort& port) {
      if (value_pass) return true;
      const int idx = (port.block == kPlantNode) ? nb : port.block;
      if (idx == param_block) return true;
      const Node& node = nodes[idx];
      const StateSpace& real = node.block->realization();
      const int j = (port.block == kPlantNode) ? plant_output_channels(model)[port.port] : port.port;
      const auto& ins = *node.in_signals;
      for (int i = 0; i < real.num_inputs(); ++i) {
        if (ins[i] >= 0 && hot[ins[i]] && real.d()(j, i) != 0.0) return true;
      }
      return false;
    };
    // Row of the signal of `port`: C x + D (rows of its inputs), and the
    // parameter's own (dC, dD) in a derivative pass. An input that is a
    // member of the algebraic loop being solved (slot >= 0) is still
    // unknown: its D enters `coupling` (value pass) instead of the row.
    const auto port_row = [&](const OutputPort& port, int member) {
      const int idx = (port.block == kPlantNode) ? nb : port.block;
      const Node& node = nodes[idx];
      const StateSpace& real = node.block->realization();
      const bool own = !value_pass && idx == param_block;
      const auto& ins = *node.in_signals;
      // Plant ports in the order are diagram slots; map to the model's channel.
      const int j = (port.block == kPlantNode) ? plant_output_channels(model)[port.port] : port.port;
      const int s = (*node.out_signals)[j];
      if (s < 0) return;
      if (!value_pass) {
        hot[s] = 1;
        written_rows.push_back(s);
      }
      r.row(s).setZero();
      if (value_pass || own) {
        const Eigen::MatrixXd& c = own ? der->dc : real.c();
        const Eigen::MatrixXd& dd = own ? der->dd : real.d();
        const Rows& src = own ? *base : r;
        r.row(s).segment(node.state_offset, real.num_states()) += c.row(j);
        for (int i = 0; i < real.num_inputs(); ++i) {
          if (ins[i] < 0 || dd(j, i) == 0.0) continue;
          if (value_pass && member >= 0 && slot[ins[i]] >= 0) {
            coupling(member, slot[ins[i]]) += dd(j, i);
          } else {
            r.row(s) += dd(j, i) * src.row(ins[i]);
          }
        }
      }
      if (!value_pass) {
        for (int i = 0; i < real.num_inputs(); ++i) {
          if (ins[i] < 0 || real.d()(j, i) == 0.0) continue;
          if (member >= 0 && slot[ins[i]] >= 0) continue;  // in `coupling`
          r.row(s) += real.d()(j, i) * r.row(ins[i]);
        }
      } else if (injection[s] >= 0) {
        r(s, injection[s]) += 1.0;
      }
    };
    const std::vector<OutputPort>& order = time_order();
    std::size_t next_loop = 0;
    for (int k = 0; k < static_cast<int>(order.size());) {
      if (next_loop < loops.size() && loops[next_loop].first == k) {
        // An algebraic loop: every member's row without the loop's own
        // terms, then (I - coupling) rows = those rows, solved together. The
        // derivative rows satisfy the same system, so its factorisation
        // from the value pass serves every parameter.
        const int begin = k, end = loops[next_loop].second;
        const int size = end - begin;
        LoopSystem& system = loop_systems[next_loop];
        ++next_loop;
        k = end;
        bool any = false;
        for (int q = begin; q < end && !any; ++q) any = reached(order[q]);
        if (!any) continue;
        for (int q = begin; q < end; ++q) slot[system.signals[q - begin]] = q - begin;
        if (value_pass) coupling = Eigen::MatrixXd::Zero(size, size);
        for (int q = begin; q < end; ++q) port_row(order[q], q - begin);
        if (value_pass) factorise(system, begin, end);
        system.solve(r);
        for (int q = begin; q < end; ++q) slot[system.signals[q - begin]] = -1;
        continue;
      }
      if (reached(order[k])) port_row(order[k], -1);
      ++k;
    }
    // Next states, once every signal is known.
    for (int idx = 0; idx <= nb; ++idx) {
      const Node& node = nodes[idx];
      const StateSpace& real = node.block->realization();
      const bool own = !value_pass && idx == param_block;
      const auto& ins = *node.in_signals;
      const int nx = real.num_states();
      if (!value_pass && !own) {
        bool reached = false;
        for (int i = 0; i < real.num_inputs() && !reached; ++i) reached = ins[i] >= 0 && hot[ins[i]];
        if (!reached) continue;  // its derivative rows are zero
      }
      for (int t = 0; t < nx; ++t) {
        auto row = x_next.row(node.state_offset + t);
        if (!value_pass) written_states.push_back(node.state_offset + t);
        row.setZero();
        if (value_pass || own) {
          const Eigen::MatrixXd& a = own ? der->da : real.a();
          const Eigen::MatrixXd& bm = own ? der->db : real.b();
          const Rows& src = own ? *base : r;
          row.segment(node.state_offset, nx) += a.row(t);
          for (int i = 0; i < real.num_inputs(); ++i) {
            if (ins[i] >= 0 && bm(t, i) != 0.0) row += bm(t, i) * src.row(ins[i]);
          }
        }
        if (!value_pass) {
          for (int i = 0; i < real.num_inputs(); ++i) {
            if (ins[i] >= 0 && real.b()(t, i) != 0.0) row += real.b()(t, i) * r.row(ins[i]);
          }
        }
      }
    }
  };

  sweep(rows, next, nullptr, -1, nullptr);

  const auto assemble = [&](const Rows& r, const Rows& x_next,
                            RealizationDerivative& out) {
    out.da = x_next.leftCols(n);
    out.db = x_next.rightCols(ni);
    out.dc.resize(measured.size(), n);
    out.dd.resize(measured.size(), ni);
    for (std::size_t k = 0; k < measured.size(); ++k) {
      out.dc.row(k) = r.row(measured[k]).leftCols(n);
      out.dd.row(k) = r.row(measured[k]).rightCols(ni);
    }
  };
  RealizationDerivative value;
  assemble(rows, next, value);

  if (derivatives != nullptr) {
    // Reuses the caller's matrices when it passes the same structure again.
    derivatives->derivatives.resize(derivatives->parameters.size());
    Rows drows = Rows::Zero(ns, width), dnext = Rows::Zero(n, width);
    for (std::size_t q = 0; q < derivatives->parameters.size(); ++q) {
      const ParameterRef& ref = parameter_ref(derivatives->parameters[q]);
      sweep(drows, dnext, &rows, ref.block,
            &d.blocks[ref.block].block->realization_derivative(ref.local));
      assemble(drows, dnext, derivatives->derivatives[q]);
    }
  }

  // Names: states "<block>.<state>", inputs and outputs as requested.
  Channels states;
  for (int idx = 0; idx <= nb; ++idx) {
    const Block& blk = *nodes[idx].block;
    const std::string prefix = idx == nb ? std::string("plant") : blk.name();
    for (const auto& s : blk.realization().states()) states.push_back({prefix + "." + s.name, s.unit});
  }
  Channels in_ch, out_ch;
  for (const auto& name : inputs) in_ch.push_back({name, ""});
  for (const auto& name : outputs) out_ch.push_back({name, ""});
  return StateSpace(std::move(value.da), std::move(value.db), std::move(value.dc),
                    std::move(value.dd), sample_time(), std::move(states), std::move(in_ch),
                    std::move(out_ch));
}

}  // namespace aerotune
