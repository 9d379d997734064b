// One loop of a tuning spec as a plain closed-loop system: spec + gains +
// axis (+ model) -> the discrete StateSpace from the loop's command to its
// controlled variable, every loop closed. For the commands that work on a
// single tuned loop (relay, fsf --spec; simulate shares find_axis and
// find_model), and what they report of it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/diagram.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune::cli {

struct SpecLoopRequest {
  std::string spec;   // tuning spec file
  std::string gains;  // gains file; "" = the spec's start values (said on stderr)
  std::string axis;   // loop name, e.g. "roll"
  std::string model;  // model name; "" = the spec's first model
  // Further closed-loop inputs after the command (signal names: exogenous
  // inputs or injection points, e.g. a plant input for a disturbance).
  std::vector<std::string> extra_inputs;
  std::string extra_inputs_flag = "input";  // names them in messages, e.g. "--disturbance-input"
};

struct SpecLoop {
  std::string spec_path;   // as requested
  std::string gains_path;  // "" when start_values
  std::string spec_name;
  std::string model_name;
  std::string axis;
  std::string command;        // input 0 of `system`
  std::string controlled;     // output 0 of `system`
  bool start_values = false;  // no gains file: the spec's start values
  // Discrete (the controller's sample time): inputs command then
  // extra_inputs, output the controlled variable.
  StateSpace system;

  // "spec r50-inner-loop, model nominal, axis roll (roll.cmd -> phi)".
  std::string description() const;
};

// The loop named `axis`; InputError "--axis 'x': ..." with did-you-mean and
// the list of axes.
const AxisSpec& find_axis(const Diagram& diagram, const std::string& axis);
// Index of the model named `name` ("" = 0); InputError "--model 'x': ...".
int find_model(const Architecture& architecture, const std::string& name);

// Loads the spec and the gains, finds axis and model, closes the loop.
// InputError (exit 2) for any bad file or name, before anything is written.
SpecLoop load_spec_loop(const SpecLoopRequest& request);

// True when `path` reads as a tuning spec (a YAML map with the top-level
// key `aerotune`, which model files do not have). False for anything else,
// including unreadable files: the caller's own loader reports those.
bool is_tuning_spec_file(const std::string& path);

// Where a loop from --spec/--gains/--axis came from, for JSON reports.
nlohmann::ordered_json spec_loop_json(const SpecLoop& loop);
// The loop runs at the controller's sample time; a record at `dt` must too
// (InputError naming --dt otherwise).
void require_sample_time(const SpecLoop& loop, double dt);
// Index of the channel `name` of a model file's closed loop, input or
// output ("" picks the only one); InputError naming `flag` and `file`.
int channel_index(const StateSpace& system, const std::string& flag, const std::string& name,
                  bool input, const std::string& file);

}  // namespace aerotune::cli
