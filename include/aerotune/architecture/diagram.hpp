// The description of a controller architecture as data: blocks whose ports
// are bound to named signals (as MATLAB's `connect`), the plant slot, the
// exogenous inputs, the analysis points and the loops (axes) that analysis
// and goals refer to. Built by the spec layer or by a template; compiled
// into an Architecture.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"

namespace aerotune {

struct BlockInstance {
  std::unique_ptr<Block> block;
  // Signal bound to each input port, in the block's port order.
  std::vector<std::string> input_signals;
  // Signal bound to each output port, in port order; "" leaves an output unused.
  std::vector<std::string> output_signals;
  // The axis the block belongs to, the prefix of its parameter names:
  // parameter kP of a block of axis "roll" is "roll.kP". Empty: the block's
  // own name is the prefix.
  std::string axis;
};

// An axis: one controlled loop (roll, pitch, yaw, heave of the cascaded
// inner loop), the signals that analysis, step metrics, the goals and the
// command line (--axis) refer to by its name.
struct AxisSpec {
  std::string name;        // "roll"
  std::string command;     // exogenous command signal, e.g. "roll.cmd"
  std::string controlled;  // controlled variable, e.g. "phi"
  std::string reference;   // reference model output for tracking, e.g. "roll.phi_ref"
  std::string actuator;    // plant input signal (analysis point), e.g. "dlat"
  // Signals whose sum is the feedforward part of the actuator command, in
  // controller units before the notch (for the feedforward-authority goal);
  // may be empty.
  std::string feedforward_output;
  std::string feedforward_input;  // input signal of the feedforward filter (for its gain bound)
  double sign = 1.0;              // actuator sign of the axis (plant input = sign * controller output)
  std::string command_filter;     // name of the command-filter block ("" when none)
};

struct Diagram {
  double sample_time = 0.0;  // controller sample time Ts (s), > 0
  std::vector<BlockInstance> blocks;
  // The plant: its input and output channel names are signal names. Each
  // model's plant block is supplied separately (one per model); this names
  // the plant's ports so the diagram can be checked without a model.
  std::vector<std::string> plant_inputs;
  std::vector<std::string> plant_outputs;
  std::vector<std::string> inputs;           // exogenous input signals
  std::vector<std::string> analysis_points;  // signals where loops can be opened / injected
  std::vector<AxisSpec> axes;

  Diagram() = default;
  Diagram(Diagram&&) = default;
  Diagram& operator=(Diagram&&) = default;
  Diagram(const Diagram& other);  // deep copy (clones the blocks)
  Diagram& operator=(const Diagram& other);
};

}  // namespace aerotune
