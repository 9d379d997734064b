#include "architecture/block_responses.hpp"

namespace aerotune::frequency_detail {

BlockResponses::BlockResponses(const Architecture& architecture, std::size_t grid_size)
    : arch_(&architecture), grid_size_(grid_size) {
  const std::size_t nb = architecture.diagram().blocks.size();
  // A block with a tunable parameter changes at every parameter point:
  // filling its grid cache would be wasted.
  tuned_.assign(nb, 0);
  for (int p : architecture.tunable_parameters()) tuned_[architecture.parameter_ref(p).block] = 1;
  cache_.resize(nb);
  now_.resize(nb);
}

bool BlockResponses::cached(int b) {
  GridCache& cache = cache_[b];
  if (cache.changes > kMaxChanges || tuned_[b]) return false;
  const std::uint64_t revision = arch_->diagram().blocks[b].block->revision();
  if (cache.revision != revision) {  // new values: start over, or give up on a tuned block
    if (cache.revision != 0) ++cache.changes;
    cache.revision = revision;
    if (cache.changes > kMaxChanges) {
      cache.g = std::vector<Eigen::MatrixXcd>();
      cache.have = std::vector<char>();
      return false;
    }
    cache.g.resize(grid_size_);
    cache.have.assign(grid_size_, 0);
  }
  return true;
}

const Eigen::MatrixXcd& BlockResponses::cached_response(int b, cd z, int k) {
  GridCache& cache = cache_[b];
  const auto at = static_cast<std::size_t>(k);
  if (!cache.have[at]) {
    arch_->diagram().blocks[b].block->frequency_response(z, cache.g[at]);
    cache.have[at] = 1;
  }
  return cache.g[at];
}

const Eigen::MatrixXcd& BlockResponses::response(int b, cd z, int k) {
  const Block& block = *arch_->diagram().blocks[b].block;
  if (const Eigen::MatrixXcd* constant = block.constant_response()) return *constant;
  if (k >= 0 && cached(b)) return cached_response(b, z, k);
  block.frequency_response(z, now_[b]);
  return now_[b];
}

}  // namespace aerotune::frequency_detail
