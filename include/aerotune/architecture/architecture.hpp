// A compiled controller architecture: the diagram's signals resolved to
// indices, its blocks ordered for evaluation, its parameters named
// "<group>.<name>", and one plant per model.
//
// Conventions:
// - Every named signal can be an injection point: naming a block-driven or
//   plant-driven signal as a closed-loop *input* adds an exogenous signal to
//   it (everything downstream sees the sum); naming it as an *output*
//   measures the sum. An exogenous input named as input drives itself.
//   With negative-feedback convention, the transfer from an injection at a
//   loop's signal to the same signal is that loop's sensitivity S, loop at a
//   time with every other loop closed (the diagonal of the MIMO S).
// - Linear analysis treats saturation as identity; the blocks' realisations
//   say so (a saturation's excess output is identically zero).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/diagram.hpp"
#include "aerotune/blocks/block.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune {

// A parameter of the architecture: which block holds it.
struct ParameterRef {
  std::string name;  // global name, "<group>.<local name>"
  int block = -1;    // index into diagram().blocks
  int local = -1;    // index into that block's parameters()
};

// Closed-loop realisation and its derivative with respect to parameters.
struct ClosedLoopDerivatives {
  std::vector<int> parameters;                   // architecture parameter indices
  std::vector<RealizationDerivative> derivatives;  // one per entry of `parameters`
};

class Architecture {
 public:
  // `plants[m]` is model m's plant as a (discrete, sample_time()) block whose
  // input/output channel names include diagram.plant_inputs / plant_outputs.
  // Throws InputError naming the signal or block for an unconnected input, a
  // signal driven twice, an unknown analysis point or loop signal, a
  // parameter name used twice, or an algebraic loop.
  Architecture(Diagram diagram, std::vector<std::unique_ptr<Block>> plants,
               std::vector<std::string> model_names);
  Architecture(const Architecture& other);  // deep copy: one per thread
  Architecture& operator=(const Architecture& other);
  Architecture(Architecture&&) noexcept;
  Architecture& operator=(Architecture&&) noexcept;
  ~Architecture();

  double sample_time() const;
  const Diagram& diagram() const;
  int num_models() const;
  const std::string& model_name(int model) const;
  const Block& plant(int model) const;

  // Parameters of every block, in diagram order.
  int num_parameters() const;
  const ParameterRef& parameter_ref(int index) const;
  const Parameter& parameter(int index) const;
  int parameter_index(const std::string& name) const;  // InputError with did-you-mean
  std::vector<int> tunable_parameters() const;
  Eigen::VectorXd parameter_values() const;
  void set_parameter_values(const Eigen::VectorXd& values);  // every parameter, as set_parameters
  void set_parameter(int index, double value);
  // Parameters `indices` to `values` (same length), rebuilding each block
  // once for all of its parameters and not at all when none of its values
  // changes. InputError as set_parameter; a block that throws is left as it
  // was, blocks before it keep their new values.
  void set_parameters(const std::vector<int>& indices, const Eigen::VectorXd& values);

  // Signals.
  int num_signals() const;
  const std::string& signal_name(int index) const;
  int signal_index(const std::string& name) const;  // InputError with did-you-mean
  bool is_exogenous(int signal) const;

  // Discrete closed loop of model `model` from `inputs` (exogenous inputs or
  // injection points) to `outputs` (any signals), every loop closed. States
  // are the blocks' states in diagram order, then the plant's.
  StateSpace closed_loop(int model, const std::vector<std::string>& inputs,
                         const std::vector<std::string>& outputs) const;
  // Same, and the derivative of (A, B, C, D) with respect to each parameter
  // in derivatives->parameters (filled in derivatives->derivatives).
  StateSpace closed_loop(int model, const std::vector<std::string>& inputs,
                         const std::vector<std::string>& outputs,
                         ClosedLoopDerivatives* derivatives) const;

  // Evaluation orders over output ports. time_order() orders every block
  // output and plant output (block == kPlantNode) by direct feedthrough, so
  // a sample's signals can be computed in sequence. frequency_order() orders
  // the controller blocks' outputs (the plant excluded: it is the cut where
  // the loops close) by any dependence. Ordering is per port, so a block
  // output that does not depend on an input (a saturation's excess in linear
  // analysis) breaks the loop it sits on.
  static constexpr int kPlantNode = -1;
  struct OutputPort {
    int block;  // index into diagram().blocks, or kPlantNode
    int port;   // output port of that block (plant: index into diagram.plant_outputs)
  };
  const std::vector<OutputPort>& time_order() const;
  // Algebraic loops through the plant's direct feedthrough: ranges [begin,
  // end) of time_order() whose outputs depend on each other at the same
  // instant, solved together (a static gain around a Tustin-discretised
  // plant). Inside the controller such a loop is refused at construction.
  const std::vector<std::pair<int, int>>& algebraic_loops() const;
  const std::vector<OutputPort>& frequency_order() const;
  // Signal indices bound to a block's ports (-1 = unused output).
  const std::vector<int>& block_input_signals(int block) const;
  const std::vector<int>& block_output_signals(int block) const;
  const std::vector<int>& plant_input_signals() const;   // one per diagram.plant_inputs
  const std::vector<int>& plant_output_signals() const;  // one per diagram.plant_outputs
  // Plant channel index in model `model` for each diagram.plant_inputs / plant_outputs entry.
  const std::vector<int>& plant_input_channels(int model) const;
  const std::vector<int>& plant_output_channels(int model) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aerotune
