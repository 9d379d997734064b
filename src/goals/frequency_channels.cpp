#include "goals/frequency_channels.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "goals/intern.hpp"

namespace aerotune::goals_detail {

struct FrequencyChannels::Channel {
  int input = 0, output = 0;  // indices into the union inputs / outputs
  std::string input_name, output_name;
  struct Memo {
    double w = -1.0;
    long long version = -1;
    std::complex<double> value;
    Eigen::VectorXcd gradient;
  };
  struct PerModel {
    std::unique_ptr<ClosedLoopFrequencyResponse> evaluator;  // built on first use
    std::vector<Memo> memo, derivative_memo;
    int memo_next = 0, derivative_memo_next = 0;
    std::vector<Eigen::MatrixXcd> out;
    std::vector<std::vector<Eigen::MatrixXcd>> dout;
  };
  std::vector<PerModel> models;
};

FrequencyChannels::FrequencyChannels(const Architecture& architecture,
                                     const std::vector<double>& grid,
                                     const std::vector<int>& tunables, int memo_size,
                                     const long long& version, GoalContextStats& stats)
    : architecture_(architecture),
      grid_(grid),
      tunables_(tunables),
      memo_size_(memo_size),
      version_(version),
      stats_(stats),
      plant_sources_(architecture.num_models(), nullptr) {}

FrequencyChannels::~FrequencyChannels() = default;

int FrequencyChannels::add(const std::string& input, const std::string& output) {
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    if (channels_[c]->input_name == input && channels_[c]->output_name == output) {
      return static_cast<int>(c);
    }
  }
  architecture_.signal_index(input);  // InputError for unknown names
  architecture_.signal_index(output);
  auto channel = std::make_unique<Channel>();
  bool added = false;
  channel->input = intern(inputs_, input, added);
  channel->output = intern(outputs_, output, added);
  channel->input_name = input;
  channel->output_name = output;
  channel->models.resize(architecture_.num_models());
  for (auto& pm : channel->models) {
    pm.memo.resize(memo_size_);
    pm.derivative_memo.resize(std::min(memo_size_, 4));
  }
  if (added) union_changed_ = true;
  channels_.push_back(std::move(channel));
  return static_cast<int>(channels_.size()) - 1;
}

std::string FrequencyChannels::name(int channel) const {
  const Channel& c = *channels_.at(channel);
  return c.input_name + " -> " + c.output_name;
}

std::pair<std::string, std::string> FrequencyChannels::signals(int channel) const {
  const Channel& c = *channels_.at(channel);
  return {c.input_name, c.output_name};
}

void FrequencyChannels::ensure_union() {
  if (!union_changed_ && grid_evaluator_) return;
  // Goals register channels as they first evaluate, so the union grows a few
  // times: each new evaluator takes the plant's grid responses over.
  grid_evaluator_ = grid_evaluator_ ? std::make_unique<ClosedLoopFrequencyResponse>(
                                          *grid_evaluator_, inputs_, outputs_)
                                    : std::make_unique<ClosedLoopFrequencyResponse>(
                                          architecture_, inputs_, outputs_, grid_);
  grid_version_ = -1;
  union_changed_ = false;
}

void FrequencyChannels::ensure_grid() {
  ensure_union();
  // A channel registered since the last sweep needs its entry swept too.
  if (grid_version_ == version_ && grid_entries_.size() == channels_.size()) return;
  grid_entries_.clear();
  for (const auto& c : channels_) grid_entries_.emplace_back(c->output, c->input);
  grid_evaluator_->evaluate_entries_on_grid(grid_entries_, grid_values_);
  grid_version_ = version_;
  ++stats_.grid_sweeps;
}

const std::complex<double>* FrequencyChannels::grid_column(int channel, int model) {
  channels_.at(channel);
  ensure_grid();
  if (model < 0 || model >= architecture_.num_models()) {
    throw InputError(fmt::format("goal context: model index {} out of range", model));
  }
  const auto column = static_cast<Eigen::Index>(channel) +
                      static_cast<Eigen::Index>(model) * static_cast<Eigen::Index>(channels_.size());
  return grid_values_.col(column).data();
}

const std::vector<double>& FrequencyChannels::inverse_bound_on_grid(const BoundProfile& profile) {
  const auto same = [&](const GridBound& g) {
    if (g.points.size() != profile.points().size()) return false;
    for (std::size_t i = 0; i < g.points.size(); ++i) {
      if (g.points[i].frequency_hz != profile.points()[i].frequency_hz ||
          g.points[i].gain_db != profile.points()[i].gain_db) {
        return false;
      }
    }
    return true;
  };
  for (const GridBound& g : bounds_) {
    if (same(g)) return g.inverse;
  }
  GridBound g;
  g.points = profile.points();
  for (double w : grid_) {
    const double f = w / kTwoPi;
    g.inverse.push_back(std::pow(10.0, -profile.segment_gain_db(profile.segment_of(f), f) / 20.0));
  }
  bounds_.push_back(std::move(g));
  return bounds_.back().inverse;
}

// The single-channel evaluator of one model, built on first use. Its grid
// is one point: it only serves off-grid frequencies. The model's first one
// takes the plant's reduction (modal or Hessenberg form) over from the grid
// evaluator, or makes it when there is none yet; the others take it over
// from that first one.
ClosedLoopFrequencyResponse& FrequencyChannels::channel_evaluator(int channel, int model) {
  Channel& c = *channels_.at(channel);
  std::unique_ptr<ClosedLoopFrequencyResponse>& e = c.models.at(model).evaluator;
  if (e) return *e;
  const ClosedLoopFrequencyResponse*& source = plant_sources_.at(model);
  std::vector<std::string> in{c.input_name}, out{c.output_name};
  if (source != nullptr) {
    e = std::make_unique<ClosedLoopFrequencyResponse>(*source, std::move(in), std::move(out));
  } else if (grid_evaluator_) {
    // The grid's evaluator has reduced every model's plant already.
    e = std::make_unique<ClosedLoopFrequencyResponse>(*grid_evaluator_, model, std::move(in),
                                                      std::move(out),
                                                      std::vector<double>{grid_.front()});
    source = e.get();
  } else {
    e = std::make_unique<ClosedLoopFrequencyResponse>(architecture_, model, std::move(in),
                                                      std::move(out),
                                                      std::vector<double>{grid_.front()});
    source = e.get();
  }
  return *e;
}

std::complex<double> FrequencyChannels::value_at(int channel, int model, double w) {
  Channel& c = *channels_.at(channel);
  Channel::PerModel& pm = c.models.at(model);
  for (const auto& m : pm.memo) {
    if (m.version == version_ && m.w == w) return m.value;
  }
  const auto it = std::lower_bound(grid_.begin(), grid_.end(), w);
  if (it != grid_.end() && *it == w) return grid_column(channel, model)[it - grid_.begin()];
  auto& e = channel_evaluator(channel, model);
  e.evaluate_at(w, pm.out);
  ++stats_.point_evaluations;
  auto& slot = pm.memo[pm.memo_next];
  pm.memo_next = (pm.memo_next + 1) % static_cast<int>(pm.memo.size());
  slot.w = w;
  slot.version = version_;
  slot.value = pm.out[0](0, 0);
  return slot.value;
}

void FrequencyChannels::derivatives_at(int channel, int model, double w,
                                       std::complex<double>& value, Eigen::VectorXcd& gradient) {
  Channel& c = *channels_.at(channel);
  Channel::PerModel& pm = c.models.at(model);
  for (const auto& m : pm.derivative_memo) {
    if (m.version == version_ && m.w == w) {
      value = m.value;
      gradient = m.gradient;
      return;
    }
  }
  auto& e = channel_evaluator(channel, model);
  e.evaluate_with_derivatives_at(w, tunables_, pm.out, pm.dout);
  ++stats_.derivative_evaluations;
  auto& slot = pm.derivative_memo[pm.derivative_memo_next];
  pm.derivative_memo_next =
      (pm.derivative_memo_next + 1) % static_cast<int>(pm.derivative_memo.size());
  slot.w = w;
  slot.version = version_;
  slot.value = pm.out[0](0, 0);
  slot.gradient.resize(static_cast<Eigen::Index>(tunables_.size()));
  for (std::size_t j = 0; j < tunables_.size(); ++j) {
    slot.gradient(static_cast<Eigen::Index>(j)) = pm.dout[0][j](0, 0);
  }
  value = slot.value;
  gradient = slot.gradient;
}

}  // namespace aerotune::goals_detail
