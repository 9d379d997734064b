#include "architecture/plant_responses.hpp"

namespace aerotune::frequency_detail {

PlantResponses::PlantResponses(const Architecture& architecture, const std::vector<int>& models,
                               const std::vector<double>& grid_rad_s) {
  const int nu = static_cast<int>(architecture.plant_input_signals().size());
  const int ny = static_cast<int>(architecture.plant_output_signals().size());
  const int nm = static_cast<int>(models.size());
  auto grid = std::make_shared<std::vector<std::vector<Eigen::MatrixXcd>>>(nm);
  for (int m = 0; m < nm; ++m) {
    const int model = models[m];
    const StateSpace& full = architecture.plant(model).realization();
    const auto& in_ch = architecture.plant_input_channels(model);
    const auto& out_ch = architecture.plant_output_channels(model);
    Eigen::MatrixXd b(full.num_states(), nu), c(ny, full.num_states()), d(ny, nu);
    for (int i = 0; i < nu; ++i) b.col(i) = full.b().col(in_ch[i]);
    for (int j = 0; j < ny; ++j) {
      c.row(j) = full.c().row(out_ch[j]);
      for (int i = 0; i < nu; ++i) d(j, i) = full.d()(out_ch[j], in_ch[i]);
    }
    // The reduction (modal or Hessenberg form) depends on A alone: the
    // restricted plant is the full one's sub-block, to rounding.
    evaluators_.emplace_back(StateSpace(full.a(), b, c, d, full.sample_time()));
    (*grid)[m].resize(grid_rad_s.size());
    for (std::size_t k = 0; k < grid_rad_s.size(); ++k) {
      evaluators_[m].at_rad_s(grid_rad_s[k], (*grid)[m][k]);
    }
  }
  grid_ = std::move(grid);
  memo_.resize(kMemo);
  for (Memo& slot : memo_) slot.p.assign(nm, Eigen::MatrixXcd(ny, nu));
}

PlantResponses::PlantResponses(const PlantResponses& other)
    : grid_(other.grid_), evaluators_(other.evaluators_), memo_(other.memo_.size()) {
  for (std::size_t i = 0; i < memo_.size(); ++i) memo_[i].p = other.memo_.front().p;
}

PlantResponses::PlantResponses(const PlantResponses& other, int model,
                               const std::vector<double>& grid_rad_s)
    : evaluators_{other.evaluators_.at(static_cast<std::size_t>(model))} {
  auto grid = std::make_shared<std::vector<std::vector<Eigen::MatrixXcd>>>(1);
  (*grid)[0].resize(grid_rad_s.size());
  for (std::size_t k = 0; k < grid_rad_s.size(); ++k) evaluators_[0].at_rad_s(grid_rad_s[k], (*grid)[0][k]);
  grid_ = std::move(grid);
  memo_.resize(kMemo);
  const Eigen::MatrixXcd& p = other.memo_.front().p.at(static_cast<std::size_t>(model));
  for (Memo& slot : memo_) slot.p.assign(1, Eigen::MatrixXcd(p.rows(), p.cols()));
}

const std::vector<Eigen::MatrixXcd>& PlantResponses::at(double w) {
  for (const Memo& slot : memo_) {
    if (slot.w == w) return slot.p;
  }
  Memo& slot = memo_[static_cast<std::size_t>(memo_next_)];
  memo_next_ = (memo_next_ + 1) % kMemo;
  for (int m = 0; m < num_models(); ++m) evaluators_[m].at_rad_s(w, slot.p[m]);
  slot.w = w;
  return slot.p;
}

}  // namespace aerotune::frequency_detail
