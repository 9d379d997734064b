// The controller blocks' frequency responses for the closed-loop frequency
// evaluator. Most blocks (filters, notches, sums, saturations) are fixed
// during a tune, so a block's responses on the grid are kept while its
// revision (bumped on every parameter change) holds; a block with a
// tunable parameter, or one whose values have changed more than
// kMaxChanges times, is a tuned one and is computed at every evaluation.
// A block without states is read from its constant D.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <cstdint>
#include <vector>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune::frequency_detail {

using cd = std::complex<double>;


// The point z = e^{j w Ts} of frequency w (rad/s): every path evaluates the
// blocks at the same z, so that they agree to the bit.
inline cd z_of(double w, double ts) { return std::polar(1.0, w * ts); }

class BlockResponses {
 public:
  BlockResponses(const Architecture& architecture, std::size_t grid_size);

  // Block b's response at z, grid point k (or k = -1 off the grid): its
  // constant response, its cached one, or one computed now. Valid until the
  // next call for b.
  const Eigen::MatrixXcd& response(int b, cd z, int k);
  // Whether b's grid responses are cached (a fixed block; empties the cache
  // when b's values changed since it was filled).
  bool cached(int b);
  // Block b's cached response at grid point k (computed there on first use);
  // cached(b) must hold.
  const Eigen::MatrixXcd& cached_response(int b, cd z, int k);

 private:
  static constexpr int kMaxChanges = 2;
  struct GridCache {
    std::uint64_t revision = 0;  // of the responses held (0: none)
    int changes = 0;
    std::vector<Eigen::MatrixXcd> g;  // per grid point
    std::vector<char> have;
  };
  const Architecture* arch_;
  std::size_t grid_size_;
  std::vector<char> tuned_;  // per block: has a tunable parameter (never cached)
  std::vector<GridCache> cache_;
  std::vector<Eigen::MatrixXcd> now_;  // per block: computed at the last z
};

}  // namespace aerotune::frequency_detail
