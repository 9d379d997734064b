#include "aerotune/blocks/sum.hpp"

#include <fmt/format.h>

#include <set>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

Channels sum_inputs(const std::string& block, const std::vector<double>& signs,
                    const std::vector<std::string>& names) {
  if (signs.empty()) {
    throw InputError(fmt::format("block '{}' (sum): needs at least one input sign", block));
  }
  for (std::size_t i = 0; i < signs.size(); ++i) {
    if (signs[i] != 1.0 && signs[i] != -1.0) {
      throw InputError(fmt::format("block '{}' (sum): sign {} is {}; signs must be +1 or -1",
                                   block, i + 1, signs[i]));
    }
  }
  if (names.empty()) return numbered_channels("in", static_cast<int>(signs.size()));
  if (names.size() != signs.size()) {
    throw InputError(fmt::format("block '{}' (sum): {} input names for {} signs", block,
                                 names.size(), signs.size()));
  }
  std::set<std::string> seen;
  Channels channels;
  for (const auto& name : names) {
    if (name.empty()) throw InputError(fmt::format("block '{}' (sum): empty input name", block));
    if (name == "out") {
      throw InputError(fmt::format("block '{}' (sum): input name 'out' is the output's", block));
    }
    if (!seen.insert(name).second) {
      throw InputError(fmt::format("block '{}' (sum): input name '{}' repeated", block, name));
    }
    channels.push_back({name, ""});
  }
  return channels;
}

}  // namespace

SumBlock::SumBlock(std::string name, double sample_time, std::vector<double> signs,
                   std::vector<std::string> input_names)
    : Block(name, sample_time, sum_inputs(name, signs, input_names), {{"out", ""}}, {}),
      signs_(std::move(signs)) {
  rebuild();
}

StateSpace SumBlock::build(std::vector<RealizationDerivative>& /*derivatives*/) const {
  Eigen::MatrixXd d(1, static_cast<Eigen::Index>(signs_.size()));
  for (std::size_t i = 0; i < signs_.size(); ++i) d(0, static_cast<Eigen::Index>(i)) = signs_[i];
  return StateSpace::gain(d, sample_time(), inputs(), outputs());
}

}  // namespace aerotune
