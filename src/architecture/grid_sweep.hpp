// The whole-grid sweep of the closed-loop frequency evaluator
// (evaluate_entries_on_grid): kLanes grid points at a time, one lane per
// point. Every pattern entry of every signal holds one value per lane, real
// and imaginary parts apart, so that one pass over the controller program
// serves kLanes points and its complex products run four lanes per vector
// register; the closure's rows, LU and solves run on the lanes as well.
//
// The contract, the one this file keeps: each lane's arithmetic is the
// point-by-point path's at its point, in its order (the program's steps,
// inputs and ops; the closure rows; the small LU; EntryClosure), with a
// branch of that path a per-lane select here, so the sweep gives the bits
// of evaluate_entries at every grid point.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "architecture/block_responses.hpp"
#include "architecture/controller_program.hpp"
#include "architecture/entry_closure.hpp"
#include "architecture/plant_responses.hpp"
#include "kernels/small_lu.hpp"

namespace aerotune::frequency_detail {

class GridSweep {
 public:
  static constexpr int kLanes = kernels::kLanes;
  // Whether the sweep takes this loop (at most kernels::kMaxLaneSize plant inputs).
  static bool applies(const ControllerProgram& program) {
    return program.nu <= kernels::kMaxLaneSize;
  }

  GridSweep(const Architecture& architecture, const ControllerProgram& program,
            const PlantResponses& plant, BlockResponses& blocks, EntryClosure& closure,
            const std::vector<double>& grid_rad_s);

  // out(k, e + m * entries.size()) = entry e of model m at grid point k,
  // after closure.select(entries); out sized by the caller.
  void run(const std::vector<std::pair<int, int>>& entries, Eigen::MatrixXcd& out);

 private:
  void controller(int k0);
  void fixed_coefficients(std::size_t q);
  void closure_matrix(int m, int k0);
  void solve();
  // Whether none, some or all of kLanes coefficients are zero (0, 1, 2).
  static char zero_kind(const double* re, const double* im);

  const Architecture& arch_;
  const ControllerProgram& program_;
  const PlantResponses& plant_;
  BlockResponses& blocks_;
  EntryClosure& closure_;
  const std::vector<double>& grid_;
  std::vector<int> step_of_input_;  // per program input: its step
  std::vector<double> re_, im_;     // entry values: [e * kLanes + l]
  // The input coefficients the current chunk reads: per input q, kLanes
  // values (in g_re/g_im for a stateless block, else in the fixed or tuned
  // arrays below), and whether no lane, some or all are zero.
  std::vector<double> g_re_, g_im_;  // [q * kLanes + l]
  std::vector<const double*> q_re_, q_im_;
  std::vector<char> q_zero_;
  // A fixed block's input coefficients on the padded grid while the block's
  // revision holds (0: none): per q, [k], and their zero kind per chunk.
  std::vector<std::uint64_t> fixed_revision_;
  std::vector<std::vector<double>> fixed_re_, fixed_im_;
  std::vector<std::vector<char>> fixed_zero_;
  // The closure M = I - U_y P of one model ([(i * nu + j) * kLanes + l]),
  // factored in place, and X's columns ([(c * nu + j) * kLanes + l]).
  std::vector<double> m_re_, m_im_, pivot_rows_, inverse_re_, inverse_im_, x_re_, x_im_;
  // The grid in whole chunks (the lanes past its end repeat its last
  // point), and the plant on it: [((m * ny + t) * nu + j) * padded_size_ + k].
  std::size_t padded_size_ = 0;
  std::vector<double> p_re_, p_im_;
  // Per block: its constant response (a stateless block) or null; whether
  // its grid cache serves this chunk (a fixed block); a tuned block's
  // responses at the chunk's lanes (Block's lane layout).
  std::vector<const Eigen::MatrixXcd*> constant_;
  std::vector<char> cached_;
  std::vector<std::vector<double>> tuned_re_, tuned_im_;
};

}  // namespace aerotune::frequency_detail
