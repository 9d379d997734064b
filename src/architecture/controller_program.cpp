#include "architecture/controller_program.hpp"

#include <algorithm>

namespace aerotune::frequency_detail {

ControllerProgram::ControllerProgram(const Architecture& arch, const std::vector<int>& injected,
                                     std::vector<int> measured_signals)
    : measured(std::move(measured_signals)) {
  num_signals = arch.num_signals();
  nv = static_cast<int>(injected.size());
  ny = static_cast<int>(arch.plant_output_signals().size());
  nu = static_cast<int>(arch.plant_input_signals().size());
  width = nv + ny;
  plant_input_signal = arch.plant_input_signals();
  const int ns = num_signals;
  const int nb = static_cast<int>(arch.diagram().blocks.size());
  std::vector<int> injection(ns, -1);  // source column injected at each signal
  for (int k = 0; k < nv; ++k) injection[injected[k]] = k;

  std::vector<bool> block_driven(ns, false), active(nb, false);
  for (const auto& port : arch.frequency_order()) {
    const int s = arch.block_output_signals(port.block)[port.port];
    if (s >= 0) block_driven[s] = true;
  }
  // The structural patterns, in step order (a stale input contributes nothing).
  std::vector<std::vector<bool>> pattern(ns, std::vector<bool>(width, false));
  for (int s = 0; s < ns; ++s) {
    if (arch.is_exogenous(s) && injection[s] >= 0) pattern[s][injection[s]] = true;
  }
  const auto& y_sig = arch.plant_output_signals();
  for (int j = 0; j < ny; ++j) {
    pattern[y_sig[j]][nv + j] = true;
    if (injection[y_sig[j]] >= 0) pattern[y_sig[j]][injection[y_sig[j]]] = true;
  }
  struct Pending {
    Step step;
    std::vector<std::pair<int, int>> inputs;  // (signal, input port)
  };
  std::vector<Pending> pending;
  std::vector<bool> written(ns, false);
  for (const auto& port : arch.frequency_order()) {
    const int s = arch.block_output_signals(port.block)[port.port];
    if (s < 0) continue;
    Pending p;
    p.step.block = port.block;
    p.step.port = port.port;
    p.step.signal = s;
    const auto& ins = arch.block_input_signals(port.block);
    for (std::size_t i = 0; i < ins.size(); ++i) {
      const int in = ins[i];
      if (block_driven[in] && !written[in]) continue;  // stale: reads zero
      p.inputs.emplace_back(in, static_cast<int>(i));
      for (int c = 0; c < width; ++c) {
        if (pattern[in][c]) pattern[s][c] = true;
      }
    }
    if (injection[s] >= 0) pattern[s][injection[s]] = true;
    written[s] = true;
    // A signal no source reaches (a command filter's output, when only the
    // analysis points are injected) stays zero: its step and, if it has no
    // other, its block's response are not needed.
    if (std::find(pattern[s].begin(), pattern[s].end(), true) == pattern[s].end()) continue;
    pending.push_back(std::move(p));
    active[port.block] = true;
  }
  for (int b = 0; b < nb; ++b) {
    if (active[b]) active_blocks.push_back(b);
  }

  entry_begin.assign(ns + 1, 0);
  y_begin.assign(ns, 0);
  entry_of.assign(static_cast<std::size_t>(ns) * width, -1);
  for (int s = 0; s < ns; ++s) {
    entry_begin[s] = num_entries();
    y_begin[s] = -1;
    for (int c = 0; c < width; ++c) {
      if (!pattern[s][c]) continue;
      if (c >= nv && y_begin[s] < 0) y_begin[s] = num_entries();
      entry_of[static_cast<std::size_t>(s) * width + c] = num_entries();
      column.push_back(c);
    }
    if (y_begin[s] < 0) y_begin[s] = num_entries();
  }
  entry_begin[ns] = num_entries();

  for (Pending& p : pending) {
    Step st = p.step;
    st.first_input = static_cast<int>(inputs.size());
    st.num_inputs = static_cast<int>(p.inputs.size());
    st.injection_entry = injection[st.signal] >= 0 ? entry(st.signal, injection[st.signal]) : -1;
    for (const auto& [in, input_port] : p.inputs) {
      Input q;
      q.signal = in;
      q.input_port = input_port;
      q.first_op = static_cast<int>(ops.size());
      for (int e = begin(in); e < end(in); ++e) ops.emplace_back(e, entry(st.signal, column[e]));
      q.num_ops = static_cast<int>(ops.size()) - q.first_op;
      inputs.push_back(q);
    }
    steps.push_back(st);
  }

  for (int s = 0; s < ns; ++s) {
    if (arch.is_exogenous(s) && injection[s] >= 0) {
      source_entries.emplace_back(entry(s, injection[s]), 1.0);
    }
  }
  for (int j = 0; j < ny; ++j) {
    source_entries.emplace_back(entry(y_sig[j], nv + j), 1.0);
    if (injection[y_sig[j]] >= 0) {
      source_entries.emplace_back(entry(y_sig[j], injection[y_sig[j]]), 1.0);
    }
  }

  affected.resize(nb);
  std::vector<bool> hot(ns);
  for (int b = 0; b < nb; ++b) {
    std::fill(hot.begin(), hot.end(), false);
    for (std::size_t q = 0; q < steps.size(); ++q) {
      const Step& st = steps[q];
      bool dep = st.block == b;
      for (int i = 0; i < st.num_inputs && !dep; ++i) dep = hot[inputs[st.first_input + i].signal];
      if (!dep) continue;
      hot[st.signal] = true;
      affected[b].push_back(static_cast<int>(q));
    }
  }

  std::vector<bool> y_use(ny, false), y_meas(ny, false);
  for (int s : measured) {
    for (int e = y_begin[s]; e < end(s); ++e) y_use[column[e] - nv] = y_meas[column[e] - nv] = true;
    if (sees_plant(s)) outputs_see_plant = true;
  }
  for (int s : plant_input_signal) {
    for (int e = y_begin[s]; e < end(s); ++e) y_use[column[e] - nv] = true;
  }
  for (int t = 0; t < ny; ++t) {
    if (y_use[t]) y_used.push_back(t);
    if (y_meas[t]) y_measured.push_back(t);
  }
  measured_input.assign(measured.size(), -1);
  for (std::size_t k = 0; k < measured.size(); ++k) {
    for (int t = 0; t < nu; ++t) {
      if (plant_input_signal[t] == measured[k]) measured_input[k] = t;
    }
  }
}

}  // namespace aerotune::frequency_detail
