#include "aerotune/lti/state_space.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

Channels numbered_channels(const std::string& prefix, int count) {
  Channels channels;
  channels.reserve(count);
  for (int i = 1; i <= count; ++i) channels.push_back({prefix + std::to_string(i), ""});
  return channels;
}

std::vector<std::string> channel_names(const Channels& channels) {
  std::vector<std::string> names;
  names.reserve(channels.size());
  for (const auto& c : channels) names.push_back(c.name);
  return names;
}

namespace {

void check_finite(const Eigen::MatrixXd& m, const char* which) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        throw InputError(fmt::format("state-space {}({}, {}) is not finite ({})", which, i + 1,
                                     j + 1, m(i, j)));
      }
    }
  }
}

void check_channels(Channels& channels, int expected, const char* group, const char* prefix) {
  if (channels.empty()) {
    channels = numbered_channels(prefix, expected);
    return;
  }
  if (static_cast<int>(channels.size()) != expected) {
    throw InputError(fmt::format("state-space: {} {} names given for {} {}s", channels.size(),
                                 group, expected, group));
  }
  std::set<std::string> seen;
  for (const auto& c : channels) {
    if (c.name.empty()) throw InputError(fmt::format("state-space: empty {} name", group));
    if (!seen.insert(c.name).second) {
      throw InputError(fmt::format("state-space: duplicate {} name '{}'", group, c.name));
    }
  }
}

int find_channel(const Channels& channels, const std::string& name, const char* group) {
  for (std::size_t i = 0; i < channels.size(); ++i) {
    if (channels[i].name == name) return static_cast<int>(i);
  }
  throw InputError(fmt::format("no {} named '{}'{}", group, name,
                               did_you_mean(name, channel_names(channels))));
}

}  // namespace

StateSpace::StateSpace() : a_(0, 0), b_(0, 0), c_(0, 0), d_(0, 0) {}

StateSpace::StateSpace(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::MatrixXd c, Eigen::MatrixXd d,
                       double sample_time, Channels states, Channels inputs, Channels outputs)
    : a_(std::move(a)),
      b_(std::move(b)),
      c_(std::move(c)),
      d_(std::move(d)),
      ts_(sample_time),
      states_(std::move(states)),
      inputs_(std::move(inputs)),
      outputs_(std::move(outputs)) {
  const auto n = a_.rows();
  if (a_.cols() != n) {
    throw InputError(fmt::format("state-space: A is {}x{}, expected square", a_.rows(), a_.cols()));
  }
  // With no states, B and C may be given empty; size them from D.
  if (n == 0) {
    if (b_.size() == 0) b_.resize(0, d_.cols());
    if (c_.size() == 0) c_.resize(d_.rows(), 0);
  }
  const auto m = b_.cols();
  const auto p = c_.rows();
  if (b_.rows() != n) {
    throw InputError(fmt::format("state-space: B has {} rows, expected {} (states)", b_.rows(), n));
  }
  if (c_.cols() != n) {
    throw InputError(fmt::format("state-space: C has {} columns, expected {} (states)", c_.cols(), n));
  }
  if (d_.size() == 0 && (p == 0 || m == 0)) d_.resize(p, m);
  if (d_.rows() != p || d_.cols() != m) {
    throw InputError(fmt::format("state-space: D is {}x{}, expected {}x{} (outputs x inputs)",
                                 d_.rows(), d_.cols(), p, m));
  }
  check_finite(a_, "A");
  check_finite(b_, "B");
  check_finite(c_, "C");
  check_finite(d_, "D");
  if (!std::isfinite(ts_) || ts_ < 0.0) {
    throw InputError(fmt::format("state-space: sample time {} must be finite and >= 0", ts_));
  }
  check_channels(states_, static_cast<int>(n), "state", "x");
  check_channels(inputs_, static_cast<int>(m), "input", "u");
  check_channels(outputs_, static_cast<int>(p), "output", "y");
}

StateSpace StateSpace::gain(Eigen::MatrixXd d, double sample_time, Channels inputs,
                            Channels outputs) {
  const auto p = d.rows();
  const auto m = d.cols();
  return StateSpace(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, m), Eigen::MatrixXd(p, 0),
                    std::move(d), sample_time, {}, std::move(inputs), std::move(outputs));
}

int StateSpace::input_index(const std::string& name) const {
  return find_channel(inputs_, name, "input");
}
int StateSpace::output_index(const std::string& name) const {
  return find_channel(outputs_, name, "output");
}
int StateSpace::state_index(const std::string& name) const {
  return find_channel(states_, name, "state");
}

StateSpace StateSpace::select(const std::vector<std::string>& inputs,
                              const std::vector<std::string>& outputs) const {
  std::vector<int> in, out;
  for (const auto& name : inputs) in.push_back(input_index(name));
  for (const auto& name : outputs) out.push_back(output_index(name));
  return select_indices(in, out);
}

StateSpace StateSpace::select_indices(const std::vector<int>& inputs,
                                      const std::vector<int>& outputs) const {
  const int n = num_states();
  Eigen::MatrixXd b(n, inputs.size()), c(outputs.size(), n), d(outputs.size(), inputs.size());
  Channels in, out;
  for (std::size_t j = 0; j < inputs.size(); ++j) {
    if (inputs[j] < 0 || inputs[j] >= num_inputs()) throw InputError("select: input index out of range");
    b.col(j) = b_.col(inputs[j]);
    in.push_back(inputs_[inputs[j]]);
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i] < 0 || outputs[i] >= num_outputs()) throw InputError("select: output index out of range");
    c.row(i) = c_.row(outputs[i]);
    out.push_back(outputs_[outputs[i]]);
    for (std::size_t j = 0; j < inputs.size(); ++j) d(i, j) = d_(outputs[i], inputs[j]);
  }
  return StateSpace(a_, b, c, d, ts_, states_, in, out);
}

StateSpace StateSpace::with_inputs(Channels inputs) const {
  return StateSpace(a_, b_, c_, d_, ts_, states_, std::move(inputs), outputs_);
}
StateSpace StateSpace::with_outputs(Channels outputs) const {
  return StateSpace(a_, b_, c_, d_, ts_, states_, inputs_, std::move(outputs));
}
StateSpace StateSpace::with_states(Channels states) const {
  return StateSpace(a_, b_, c_, d_, ts_, std::move(states), inputs_, outputs_);
}

}  // namespace aerotune
