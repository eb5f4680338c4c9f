#include "core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "core/environment.hpp"

namespace anyrig {

int thread_count(int requested) {
  if (requested > 0) return requested;
  if (environment().cpu_threads > 0) return environment().cpu_threads;
  const unsigned h = std::thread::hardware_concurrency();
  return static_cast<int>(std::clamp(h == 0 ? 1u : h, 1u, 64u));
}

void parallel_for(std::int64_t tasks, int workers, const std::function<void(std::int64_t, int)>& fn) {
  if (tasks <= 0) return;
  workers = static_cast<int>(std::clamp<std::int64_t>(workers, 1, tasks));
  if (workers == 1) {  // in order on the caller's thread: the first failure stops the rest
    for (std::int64_t t = 0; t < tasks; ++t) fn(t, 0);
    return;
  }
  std::atomic<std::int64_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mu;
  std::int64_t first_failed = tasks;
  std::exception_ptr error;
  auto body = [&](int worker) {
    for (std::int64_t t; !failed.load(std::memory_order_relaxed) && (t = next.fetch_add(1)) < tasks;) {
      try {
        fn(t, worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (t < first_failed) first_failed = t, error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(workers - 1));
  for (int w = 1; w < workers; ++w) pool.emplace_back(body, w);
  body(0);
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace anyrig
