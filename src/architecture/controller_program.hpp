// The controller part of a loop cut at the plant, compiled for one request
// (injected inputs v, measured outputs): the one description of the
// controller that the frequency evaluator's point-by-point path and its
// whole-grid sweep both run.
//
// Each signal is a row of coefficients over the sources [v; y] (the
// requested inputs, then the plant outputs). Going through the controller
// blocks' output ports in dependence order, each step sets its signal's row
// to the sum of its block's response times its input signals' rows (plus 1
// at its own column where it is injected), which gives the plant inputs as
// u = U_v v + U_y y; closing the plant y = P u then gives
//   u = (I - U_y P)^-1 U_v v,   and any signal m = R_mv v + R_my P u.
//
// Rows are sparse (each axis of a cascaded loop sees a few sources), so a
// row holds only the entries of its structural pattern: entries
// [begin(s), end(s)) of signal s, at columns column[e] in ascending order,
// the plant-output (y) columns from y_begin(s). An entry outside the
// pattern is exactly zero, so leaving it out skips only additions of zero.
#pragma once

#include <complex>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune::frequency_detail {

using cd = std::complex<double>;

struct ControllerProgram {
  // Builds the program of `architecture` for sources injected at signals
  // `injected` (signal indices, one per source column v) and outputs
  // measured at signals `measured`.
  ControllerProgram(const Architecture& architecture, const std::vector<int>& injected,
                    std::vector<int> measured);

  int num_signals = 0;
  int nv = 0, ny = 0, nu = 0;  // requested inputs, plant outputs, plant inputs
  int width = 0;               // nv + ny source columns

  // The pattern: signal s's entries [entry_begin[s], entry_begin[s + 1]),
  // its y columns from y_begin[s]; the column of entry e.
  std::vector<int> entry_begin, y_begin, column;
  int num_entries() const { return static_cast<int>(column.size()); }
  int begin(int s) const { return entry_begin[s]; }
  int end(int s) const { return entry_begin[s + 1]; }
  bool sees_plant(int s) const { return y_begin[s] != entry_begin[s + 1]; }
  // Entry of signal s at column c, or -1 outside the pattern.
  int entry(int s, int c) const { return entry_of[static_cast<std::size_t>(s) * width + c]; }

  // One step per used controller output port, in dependence order. A step
  // whose signal no source reaches is left out (it stays zero), and so is
  // an input that some step reads before the step that writes it
  // (possible only through a structurally zero dependence: it reads zero).
  struct Step {
    int block = 0, port = 0, signal = 0;
    int first_input = 0, num_inputs = 0;  // into inputs
    int injection_entry = -1;             // the entry its injection adds 1 to, or -1
  };
  // A step's input: the coefficient G(port, input_port) of its block's
  // response multiplies the input signal's row and adds it to the step's
  // row, entry by entry: ops [first_op, first_op + num_ops) of (source
  // entry, target entry), in column order.
  struct Input {
    int signal = 0, input_port = 0;
    int first_op = 0, num_ops = 0;
  };
  std::vector<Step> steps;
  std::vector<Input> inputs;
  std::vector<std::pair<int, int>> ops;
  // The entries of the source rows (the injected inputs and the plant
  // outputs), constant: (entry, value).
  std::vector<std::pair<int, double>> source_entries;
  // Blocks whose response some step reads.
  std::vector<int> active_blocks;
  // Per block: the steps whose rows depend on its parameters.
  std::vector<std::vector<int>> affected;

  // The closure. Plant input i is signal plant_input_signal[i]; measured
  // output o is signal measured[o], and plant input measured_input[o] (or -1).
  std::vector<int> plant_input_signal, measured, measured_input;
  // Whether some measured row has a y column (else every output is R_mv and
  // no closure is needed); the rows of Y = P X the closure and its
  // derivative read (the y columns of the plant-input and measured rows),
  // and those of the measured rows.
  bool outputs_see_plant = false;
  std::vector<int> y_used, y_measured;

 private:
  std::vector<int> entry_of;  // [s * width + c]: entry or -1
};

}  // namespace aerotune::frequency_detail
