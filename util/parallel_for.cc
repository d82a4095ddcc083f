#include "util/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "util/thread_count.h"

namespace sceneglue {

void ParallelFor(size_t count, int threads, const std::function<void(size_t)>& fn) {
  const int n = std::max(1, std::min<int>(threads > 0 ? threads : ResolveThreadCount(0).threads,
                                          static_cast<int>(std::max<size_t>(count, 1))));
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first;
  std::mutex error_mutex;
  auto work = [&] {
    for (size_t i; !failed && (i = next++) < count;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!first) first = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < n; ++t) workers.emplace_back(work);
  work();  // the calling thread works too
  for (std::thread& w : workers) w.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace sceneglue
