// Independent jobs 0..count-1 on a pool of threads: each job writes only its
// own result, so the outcome does not depend on the thread count. The
// exception of the lowest-numbered failing job is rethrown (the others
// stop at their next job).
#pragma once

#include <cstddef>
#include <functional>

namespace aerotune::uncertainty_detail {

// `threads` 0: every hardware thread. Returns the number of threads used.
// `after` (may be empty) runs serialised after each job with the count done.
int parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& job,
                 const std::function<void(std::size_t)>& after = {});

}  // namespace aerotune::uncertainty_detail
