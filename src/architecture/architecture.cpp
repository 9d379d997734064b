#include "aerotune/architecture/architecture.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <unordered_map>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "architecture/structure.hpp"

namespace aerotune {

Diagram::Diagram(const Diagram& other)
    : sample_time(other.sample_time),
      plant_inputs(other.plant_inputs),
      plant_outputs(other.plant_outputs),
      inputs(other.inputs),
      analysis_points(other.analysis_points),
      axes(other.axes) {
  blocks.reserve(other.blocks.size());
  for (const auto& b : other.blocks) {
    blocks.push_back({b.block ? b.block->clone() : nullptr, b.input_signals, b.output_signals,
                      b.axis});
  }
}

Diagram& Diagram::operator=(const Diagram& other) {
  if (this != &other) *this = Diagram(other);
  return *this;
}

namespace {

enum class ProducerKind { kNone, kExogenous, kBlock, kPlant };

struct Producer {
  ProducerKind kind = ProducerKind::kNone;
  int index = -1;  // block index (kBlock) or input index (kExogenous)
  int port = -1;   // output port (kBlock) or plant output slot (kPlant)
};

std::string describe(const Producer& p, const Diagram& d) {
  switch (p.kind) {
    case ProducerKind::kExogenous:
      return "the exogenous inputs";
    case ProducerKind::kBlock:
      return fmt::format("block '{}' output '{}'", d.blocks[p.index].block->name(),
                         d.blocks[p.index].block->outputs()[p.port].name);
    case ProducerKind::kPlant:
      return fmt::format("the plant output '{}'", d.plant_outputs[p.port]);
    case ProducerKind::kNone:
      break;
  }
  return "nothing";
}

}  // namespace

struct Architecture::Impl {
  Diagram diagram;
  std::vector<std::unique_ptr<Block>> plants;
  std::vector<std::string> model_names;

  std::vector<std::string> signal_names;
  std::unordered_map<std::string, int> signal_lookup;
  std::vector<Producer> producers;
  std::vector<std::vector<int>> block_in, block_out;
  std::vector<int> plant_in_sig, plant_out_sig;
  std::vector<std::vector<int>> plant_in_ch, plant_out_ch;
  std::vector<ParameterRef> params;
  std::unordered_map<std::string, int> param_lookup;
  std::vector<Architecture::OutputPort> time_order, freq_order;
  std::vector<std::pair<int, int>> algebraic_loops;

  int intern(const std::string& name) {
    auto it = signal_lookup.find(name);
    if (it != signal_lookup.end()) return it->second;
    const int index = static_cast<int>(signal_names.size());
    signal_names.push_back(name);
    signal_lookup.emplace(name, index);
    producers.emplace_back();
    return index;
  }

  int find_signal(const std::string& name, const std::string& context) const {
    auto it = signal_lookup.find(name);
    if (it == signal_lookup.end()) {
      throw InputError(fmt::format("{}: no signal named '{}'{}", context, name,
                                   did_you_mean(name, signal_names)));
    }
    return it->second;
  }

  void set_producer(int signal, Producer p) {
    if (producers[signal].kind != ProducerKind::kNone) {
      throw InputError(fmt::format("signal '{}' is driven twice: by {} and by {}",
                                   signal_names[signal], describe(producers[signal], diagram),
                                   describe(p, diagram)));
    }
    producers[signal] = p;
  }

  void compile();
  void bind_plants();
  void order_blocks();
};

void Architecture::Impl::compile() {
  const Diagram& d = diagram;
  if (!(d.sample_time > 0.0)) {
    throw InputError(fmt::format("architecture: sample_time must be > 0 (got {})", d.sample_time));
  }
  // Producers: exogenous inputs, block outputs, plant outputs.
  for (std::size_t i = 0; i < d.inputs.size(); ++i) {
    set_producer(intern(d.inputs[i]), {ProducerKind::kExogenous, static_cast<int>(i), -1});
  }
  block_out.resize(d.blocks.size());
  block_in.resize(d.blocks.size());
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const auto& inst = d.blocks[b];
    if (!inst.block) throw InputError(fmt::format("architecture: block {} is empty", b + 1));
    const Block& blk = *inst.block;
    if (std::abs(blk.sample_time() - d.sample_time) > 1e-12 * d.sample_time) {
      throw InputError(fmt::format("block '{}': sample time {} s differs from the architecture's {} s",
                                   blk.name(), blk.sample_time(), d.sample_time));
    }
    if (inst.output_signals.size() != blk.outputs().size()) {
      throw InputError(fmt::format("block '{}': {} output signals bound, the block has {} outputs",
                                   blk.name(), inst.output_signals.size(), blk.outputs().size()));
    }
    if (inst.input_signals.size() != blk.inputs().size()) {
      throw InputError(fmt::format("block '{}': {} input signals bound, the block has {} inputs",
                                   blk.name(), inst.input_signals.size(), blk.inputs().size()));
    }
    for (std::size_t j = 0; j < inst.output_signals.size(); ++j) {
      if (inst.output_signals[j].empty()) {
        block_out[b].push_back(-1);
        continue;
      }
      const int s = intern(inst.output_signals[j]);
      set_producer(s, {ProducerKind::kBlock, static_cast<int>(b), static_cast<int>(j)});
      block_out[b].push_back(s);
    }
  }
  for (std::size_t j = 0; j < d.plant_outputs.size(); ++j) {
    const int s = intern(d.plant_outputs[j]);
    set_producer(s, {ProducerKind::kPlant, -1, static_cast<int>(j)});
    plant_out_sig.push_back(s);
  }
  // Consumers: every block input and plant input must name a driven signal.
  const auto require_driven = [&](const std::string& name, const std::string& who) {
    auto it = signal_lookup.find(name);
    if (it == signal_lookup.end() || producers[it->second].kind == ProducerKind::kNone) {
      std::vector<std::string> driven;
      for (std::size_t s = 0; s < signal_names.size(); ++s) {
        if (producers[s].kind != ProducerKind::kNone) driven.push_back(signal_names[s]);
      }
      throw InputError(fmt::format(
          "{} reads signal '{}', which no block output, plant output or exogenous input drives{}",
          who, name, did_you_mean(name, driven)));
    }
    return it->second;
  };
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const Block& blk = *d.blocks[b].block;
    for (std::size_t i = 0; i < d.blocks[b].input_signals.size(); ++i) {
      block_in[b].push_back(require_driven(
          d.blocks[b].input_signals[i],
          fmt::format("block '{}' input '{}'", blk.name(), blk.inputs()[i].name)));
    }
  }
  for (const auto& name : d.plant_inputs) {
    plant_in_sig.push_back(require_driven(name, fmt::format("plant input '{}'", name)));
  }
  for (const auto& name : d.analysis_points) find_signal(name, "analysis point");
  for (const auto& loop : d.axes) {
    const std::string ctx = fmt::format("axis '{}'", loop.name);
    for (const std::string* s : {&loop.command, &loop.controlled, &loop.reference, &loop.actuator,
                                 &loop.feedforward_output, &loop.feedforward_input}) {
      if (!s->empty()) find_signal(*s, ctx);
    }
  }
  // Parameters: "<group>.<name>", unique.
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const auto& inst = d.blocks[b];
    const std::string prefix = inst.axis.empty() ? inst.block->name() : inst.axis;
    const auto& ps = inst.block->parameters();
    for (std::size_t l = 0; l < ps.size(); ++l) {
      ParameterRef ref{prefix + "." + ps[l].name, static_cast<int>(b), static_cast<int>(l)};
      if (!param_lookup.emplace(ref.name, static_cast<int>(params.size())).second) {
        throw InputError(fmt::format(
            "parameter '{}' is defined twice (block '{}' and block '{}'); give one block another group",
            ref.name, d.blocks[params[param_lookup[ref.name]].block].block->name(),
            inst.block->name()));
      }
      params.push_back(ref);
    }
  }
  bind_plants();
  order_blocks();
}

void Architecture::Impl::bind_plants() {
  if (plants.empty()) throw InputError("architecture: at least one model (plant) is required");
  if (model_names.size() != plants.size()) {
    throw InputError("architecture: one model name per plant is required");
  }
  for (std::size_t m = 0; m < plants.size(); ++m) {
    const Block& p = *plants[m];
    if (std::abs(p.sample_time() - diagram.sample_time) > 1e-12 * diagram.sample_time) {
      throw InputError(fmt::format("model '{}': plant sample time {} s differs from the controller's {} s",
                                   model_names[m], p.sample_time(), diagram.sample_time));
    }
    const auto in_names = channel_names(p.inputs());
    const auto out_names = channel_names(p.outputs());
    std::vector<int> in_ch, out_ch;
    for (const auto& name : diagram.plant_inputs) {
      auto it = std::find(in_names.begin(), in_names.end(), name);
      if (it == in_names.end()) {
        throw InputError(fmt::format("model '{}' has no input '{}'{}", model_names[m], name,
                                     did_you_mean(name, in_names)));
      }
      in_ch.push_back(static_cast<int>(it - in_names.begin()));
    }
    for (const auto& name : diagram.plant_outputs) {
      auto it = std::find(out_names.begin(), out_names.end(), name);
      if (it == out_names.end()) {
        throw InputError(fmt::format("model '{}' has no output '{}'{}", model_names[m], name,
                                     did_you_mean(name, out_names)));
      }
      out_ch.push_back(static_cast<int>(it - out_names.begin()));
    }
    plant_in_ch.push_back(std::move(in_ch));
    plant_out_ch.push_back(std::move(out_ch));
  }
}

void Architecture::Impl::order_blocks() {
  using Port = Architecture::OutputPort;
  const int nb = static_cast<int>(diagram.blocks.size());
  // Nodes: every block output port, then every plant output slot.
  std::vector<Port> nodes;
  std::vector<int> first_node(nb + 1, 0);
  for (int b = 0; b < nb; ++b) {
    first_node[b] = static_cast<int>(nodes.size());
    for (std::size_t j = 0; j < diagram.blocks[b].block->outputs().size(); ++j) {
      nodes.push_back({b, static_cast<int>(j)});
    }
  }
  first_node[nb] = static_cast<int>(nodes.size());
  for (std::size_t k = 0; k < plant_out_sig.size(); ++k) {
    nodes.push_back({Architecture::kPlantNode, static_cast<int>(k)});
  }
  const int nn = static_cast<int>(nodes.size());

  // Plant feedthrough between the diagram's plant slots, union over models.
  DependencePattern plant_feed =
      DependencePattern::Constant(plant_out_sig.size(), plant_in_sig.size(), false);
  for (std::size_t m = 0; m < plants.size(); ++m) {
    const DependencePattern f = feedthrough_pattern(*plants[m]);
    for (std::size_t k = 0; k < plant_out_sig.size(); ++k) {
      for (std::size_t i = 0; i < plant_in_sig.size(); ++i) {
        plant_feed(k, i) = plant_feed(k, i) || f(plant_out_ch[m][k], plant_in_ch[m][i]);
      }
    }
  }
  const auto node_of_signal = [&](int signal) {
    const Producer& p = producers[signal];
    if (p.kind == ProducerKind::kBlock) return first_node[p.index] + p.port;
    if (p.kind == ProducerKind::kPlant) return first_node[nb] + p.port;
    return -1;
  };
  const auto node_name = [&](int q) {
    const Port& p = nodes[q];
    if (p.block == Architecture::kPlantNode) return "plant." + diagram.plant_outputs[p.port];
    const Block& blk = *diagram.blocks[p.block].block;
    return blk.name() + "." + blk.outputs()[p.port].name;
  };
  // Edges q -> r where node r depends on node q: the producers of the
  // inputs r depends on. `with_plant_feedthrough` false leaves out the
  // plant's own u -> y dependence.
  const auto edges = [&](const std::vector<bool>& active,
                         const std::vector<DependencePattern>& block_pattern,
                         bool with_plant_feedthrough) {
    std::vector<std::vector<int>> succ(nn);
    for (int q = 0; q < nn; ++q) {
      if (!active[q]) continue;
      const Port& p = nodes[q];
      const bool at_plant = p.block == Architecture::kPlantNode;
      if (at_plant && !with_plant_feedthrough) continue;
      const std::vector<int>& ins = at_plant ? plant_in_sig : block_in[p.block];
      for (std::size_t i = 0; i < ins.size(); ++i) {
        const bool dep = at_plant ? plant_feed(p.port, i) : block_pattern[p.block](p.port, i);
        if (!dep) continue;
        const int from = node_of_signal(ins[i]);
        if (from < 0 || !active[from]) continue;
        succ[from].push_back(q);
      }
    }
    return succ;
  };
  // Kahn's algorithm over `active` nodes. Deterministic: always the lowest
  // ready index, so an unconstrained diagram keeps its written order. A
  // cycle is an InputError naming it.
  const auto sort = [&](const std::vector<bool>& active,
                        const std::vector<std::vector<int>>& succ, const char* what) {
    std::vector<int> indegree(nn, 0);
    for (int q = 0; q < nn; ++q) {
      for (int r : succ[q]) ++indegree[r];
    }
    std::vector<Port> order;
    std::vector<bool> done(nn, false);
    int remaining = 0;
    for (int q = 0; q < nn; ++q) remaining += active[q] ? 1 : 0;
    while (remaining > 0) {
      int pick = -1;
      for (int q = 0; q < nn && pick < 0; ++q) {
        if (active[q] && !done[q] && indegree[q] == 0) pick = q;
      }
      if (pick < 0) {
        std::vector<int> rest;
        for (int q = 0; q < nn; ++q) {
          if (active[q] && !done[q]) rest.push_back(q);
        }
        const auto cycle = find_cycle(rest, [&](int q) { return succ[q]; });
        std::string path;
        for (int q : cycle) path += node_name(q) + " -> ";
        path += cycle.empty() ? std::string("?") : node_name(cycle.front());
        throw InputError(fmt::format("{}: {}", what, path));
      }
      done[pick] = true;
      --remaining;
      order.push_back(nodes[pick]);
      for (int r : succ[pick]) --indegree[r];
    }
    return order;
  };
  const auto node_index = [&](const Port& p) {
    return p.block == Architecture::kPlantNode ? first_node[nb] + p.port
                                               : first_node[p.block] + p.port;
  };

  std::vector<DependencePattern> feed(nb), dep(nb);
  for (int b = 0; b < nb; ++b) {
    feed[b] = feedthrough_pattern(*diagram.blocks[b].block);
    dep[b] = dependence_pattern(*diagram.blocks[b].block);
  }
  const std::vector<bool> all(nn, true);
  // Inside the controller a loop of direct feedthrough has no solution the
  // controller could compute sample by sample: refused.
  const std::vector<Port> controller_order =
      sort(all, edges(all, feed, false),
           "algebraic loop (every block output on it depends on its input at the same "
           "instant)");
  // Through the plant's direct feedthrough (a Tustin-discretised plant and
  // a static or proper controller) a loop is solved jointly: each strongly
  // connected component becomes one step of the time order, its ports in
  // the controller's own order.
  const std::vector<std::vector<int>> succ = edges(all, feed, true);
  const std::vector<int> component = strongly_connected_components(succ);
  const int nc = component.empty() ? 0 : *std::max_element(component.begin(), component.end()) + 1;
  std::vector<std::vector<int>> members(nc);
  std::vector<bool> self_loop(nc, false);
  for (int q = 0; q < nn; ++q) {
    for (int r : succ[q]) self_loop[component[q]] = self_loop[component[q]] || r == q;
  }
  for (const Port& p : controller_order) members[component[node_index(p)]].push_back(node_index(p));
  std::vector<std::vector<int>> component_succ(nc);
  for (int q = 0; q < nn; ++q) {
    for (int r : succ[q]) {
      if (component[q] != component[r]) component_succ[component[q]].push_back(component[r]);
    }
  }
  std::vector<int> indegree(nc, 0);
  for (int c = 0; c < nc; ++c) {
    for (int r : component_succ[c]) ++indegree[r];
  }
  // Components are numbered by lowest node: picking the lowest ready one
  // gives today's order when there is no loop.
  time_order.clear();
  algebraic_loops.clear();
  std::vector<bool> emitted(nc, false);
  for (int step = 0; step < nc; ++step) {
    int pick = -1;
    for (int c = 0; c < nc && pick < 0; ++c) {
      if (!emitted[c] && indegree[c] == 0) pick = c;
    }
    emitted[pick] = true;
    const int begin = static_cast<int>(time_order.size());
    for (int q : members[pick]) time_order.push_back(nodes[q]);
    if (members[pick].size() > 1 || self_loop[pick]) {
      algebraic_loops.push_back({begin, static_cast<int>(time_order.size())});
    }
    for (int r : component_succ[pick]) --indegree[r];
  }
  std::vector<bool> controller(nn, false);
  for (int q = 0; q < first_node[nb]; ++q) controller[q] = true;
  freq_order = sort(controller, edges(controller, dep, true),
                    "feedback loop inside the controller that does not pass through the plant "
                    "(not supported by the frequency-domain evaluation)");
}

Architecture::Architecture(Diagram diagram, std::vector<std::unique_ptr<Block>> plants,
                           std::vector<std::string> model_names)
    : impl_(std::make_unique<Impl>()) {
  impl_->diagram = std::move(diagram);
  impl_->plants = std::move(plants);
  impl_->model_names = std::move(model_names);
  impl_->compile();
}

Architecture::Architecture(const Architecture& other) : impl_(std::make_unique<Impl>()) {
  *this = other;
}

Architecture& Architecture::operator=(const Architecture& other) {
  if (this == &other) return *this;
  auto impl = std::make_unique<Impl>();
  const Impl& o = *other.impl_;
  impl->diagram = o.diagram;  // deep copy
  for (const auto& p : o.plants) impl->plants.push_back(p->clone());
  impl->model_names = o.model_names;
  impl->signal_names = o.signal_names;
  impl->signal_lookup = o.signal_lookup;
  impl->producers = o.producers;
  impl->block_in = o.block_in;
  impl->block_out = o.block_out;
  impl->plant_in_sig = o.plant_in_sig;
  impl->plant_out_sig = o.plant_out_sig;
  impl->plant_in_ch = o.plant_in_ch;
  impl->plant_out_ch = o.plant_out_ch;
  impl->params = o.params;
  impl->param_lookup = o.param_lookup;
  impl->time_order = o.time_order;
  impl->freq_order = o.freq_order;
  impl->algebraic_loops = o.algebraic_loops;
  impl_ = std::move(impl);
  return *this;
}

Architecture::Architecture(Architecture&&) noexcept = default;
Architecture& Architecture::operator=(Architecture&&) noexcept = default;
Architecture::~Architecture() = default;

double Architecture::sample_time() const { return impl_->diagram.sample_time; }
const Diagram& Architecture::diagram() const { return impl_->diagram; }
int Architecture::num_models() const { return static_cast<int>(impl_->plants.size()); }
const std::string& Architecture::model_name(int model) const { return impl_->model_names.at(model); }
const Block& Architecture::plant(int model) const { return *impl_->plants.at(model); }

int Architecture::num_parameters() const { return static_cast<int>(impl_->params.size()); }
const ParameterRef& Architecture::parameter_ref(int index) const { return impl_->params.at(index); }
const Parameter& Architecture::parameter(int index) const {
  const ParameterRef& r = impl_->params.at(index);
  return impl_->diagram.blocks[r.block].block->parameters()[r.local];
}

int Architecture::parameter_index(const std::string& name) const {
  auto it = impl_->param_lookup.find(name);
  if (it == impl_->param_lookup.end()) {
    std::vector<std::string> names;
    for (const auto& p : impl_->params) names.push_back(p.name);
    std::string hint = did_you_mean(name, names);
    // A block-qualified name ("roll.notch.wz") is too far from the short
    // one ("roll.wz") for the edit distance: try the first and last parts.
    const auto first = name.find('.'), last = name.rfind('.');
    if (hint.empty() && first != std::string::npos && last != first) {
      const std::string short_name = name.substr(0, first) + name.substr(last);
      if (impl_->param_lookup.count(short_name) != 0) {
        hint = " (did you mean '" + short_name + "'?)";
      }
    }
    throw InputError(fmt::format("no parameter named '{}'{}", name, hint));
  }
  return it->second;
}

std::vector<int> Architecture::tunable_parameters() const {
  std::vector<int> out;
  for (int i = 0; i < num_parameters(); ++i) {
    if (parameter(i).tunable) out.push_back(i);
  }
  return out;
}

Eigen::VectorXd Architecture::parameter_values() const {
  Eigen::VectorXd v(num_parameters());
  for (int i = 0; i < num_parameters(); ++i) v(i) = parameter(i).value;
  return v;
}

void Architecture::set_parameter_values(const Eigen::VectorXd& values) {
  if (values.size() != num_parameters()) {
    throw InputError(fmt::format("{} parameter values given, the architecture has {}", values.size(),
                                 num_parameters()));
  }
  std::vector<int> all(static_cast<std::size_t>(num_parameters()));
  for (int i = 0; i < num_parameters(); ++i) all[static_cast<std::size_t>(i)] = i;
  set_parameters(all, values);
}

void Architecture::set_parameter(int index, double value) {
  const ParameterRef& r = impl_->params.at(index);
  impl_->diagram.blocks[r.block].block->set_parameter(r.local, value);
}

void Architecture::set_parameters(const std::vector<int>& indices, const Eigen::VectorXd& values) {
  if (values.size() != static_cast<Eigen::Index>(indices.size())) {
    throw InputError(fmt::format("{} parameter values given for {} parameters", values.size(),
                                 indices.size()));
  }
  // Per block, in the order the blocks first appear: one rebuild for all of
  // its parameters, none when none changes.
  std::vector<int> blocks;
  for (int index : indices) {
    const int b = impl_->params.at(index).block;
    if (std::find(blocks.begin(), blocks.end(), b) == blocks.end()) blocks.push_back(b);
  }
  for (int b : blocks) {
    Block& block = *impl_->diagram.blocks[b].block;
    Eigen::VectorXd local = block.parameter_values();
    bool changed = false;
    for (std::size_t k = 0; k < indices.size(); ++k) {
      const ParameterRef& r = impl_->params[indices[k]];
      if (r.block != b) continue;
      const double v = values[static_cast<Eigen::Index>(k)];
      changed = changed || local[r.local] != v;
      local[r.local] = v;
    }
    if (changed) block.set_parameters(local);
  }
}

int Architecture::num_signals() const { return static_cast<int>(impl_->signal_names.size()); }
const std::string& Architecture::signal_name(int index) const { return impl_->signal_names.at(index); }
int Architecture::signal_index(const std::string& name) const {
  return impl_->find_signal(name, "architecture");
}
bool Architecture::is_exogenous(int signal) const {
  return impl_->producers.at(signal).kind == ProducerKind::kExogenous;
}

const std::vector<Architecture::OutputPort>& Architecture::time_order() const {
  return impl_->time_order;
}
const std::vector<std::pair<int, int>>& Architecture::algebraic_loops() const {
  return impl_->algebraic_loops;
}
const std::vector<Architecture::OutputPort>& Architecture::frequency_order() const {
  return impl_->freq_order;
}
const std::vector<int>& Architecture::block_input_signals(int block) const {
  return impl_->block_in.at(block);
}
const std::vector<int>& Architecture::block_output_signals(int block) const {
  return impl_->block_out.at(block);
}
const std::vector<int>& Architecture::plant_input_signals() const { return impl_->plant_in_sig; }
const std::vector<int>& Architecture::plant_output_signals() const { return impl_->plant_out_sig; }
const std::vector<int>& Architecture::plant_input_channels(int model) const {
  return impl_->plant_in_ch.at(model);
}
const std::vector<int>& Architecture::plant_output_channels(int model) const {
  return impl_->plant_out_ch.at(model);
}

StateSpace Architecture::closed_loop(int model, const std::vector<std::string>& inputs,
                                     const std::vector<std::string>& outputs) const {
  return closed_loop(model, inputs, outputs, nullptr);
}

}  // namespace aerotune
