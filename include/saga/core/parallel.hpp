#pragma once
// The one thread pool of the project: dataset generation, the benchmark and the ESDF each run a
// loop of independent items through it.
#include <chrono>
#include <functional>

namespace saga {

// `requested` threads, or every core for 0 (at least one). Throws saga::Error for a negative count.
int resolve_threads(int requested);

// Runs body(index, worker) for every index in [0, count) on min(threads, count) worker threads
// (worker in [0, threads): per-worker state can live in a vector indexed by it), items taken in
// order as workers free up. While they run, the calling thread calls `tick` (when given) every
// `period`. When a body throws, no further items start, and the first exception is rethrown here
// once every worker has stopped. `threads` as resolve_threads.
void parallel_for(int count, int threads, const std::function<void(int index, int worker)>& body,
                  const std::function<void()>& tick = {},
                  std::chrono::milliseconds period = std::chrono::milliseconds(250));

}  // namespace saga
