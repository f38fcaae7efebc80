#include "saga/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "saga/core/error.hpp"

namespace saga {

int resolve_threads(int requested) {
  if (requested < 0) throw error("thread count must be >= 0 (0 = every core), got ", requested);
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void parallel_for(int count, int threads, const std::function<void(int, int)>& body, const std::function<void()>& tick,
                  std::chrono::milliseconds period) {
  if (count <= 0) return;
  const int workers = std::min(resolve_threads(threads), count);
  std::atomic<int> next{0};
  std::mutex mutex;
  std::condition_variable finished;
  int running = workers;
  std::exception_ptr first_error;
  const auto work = [&](int worker) {
    for (int i; (i = next.fetch_add(1)) < count;) {
      try {
        body(i, worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!first_error) first_error = std::current_exception();
        next = count;  // no further items start
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (--running == 0) finished.notify_all();
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(workers));
  for (int w = 0; w < workers; ++w) pool.emplace_back(work, w);
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (running > 0) {
      if (tick) {
        lock.unlock();
        tick();
        lock.lock();
      }
      finished.wait_for(lock, period, [&] { return running == 0; });
    }
  }
  for (auto& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace saga
