#include "uncertainty/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace aerotune::uncertainty_detail {

int parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& job,
                 const std::function<void(std::size_t)>& after) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(count, 1)));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::exception_ptr error;
  std::size_t first_error = count;
  std::size_t done = 0;
  const auto work = [&] {
    for (;;) {
      const std::size_t j = next.fetch_add(1);
      if (j >= count || failed.load()) return;
      try {
        job(j);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (j < first_error) {
          first_error = j;
          error = std::current_exception();
        }
        failed = true;
        return;
      }
      if (after) {
        std::lock_guard<std::mutex> lock(mutex);
        after(++done);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return threads;
}

}  // namespace aerotune::uncertainty_detail
