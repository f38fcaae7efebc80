#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "saga/core/error.hpp"
#include "saga/core/parallel.hpp"

namespace saga {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceOnAnyThreadCount) {
  for (int threads : {0, 1, 2, 3, 8}) {
    for (int count : {0, 1, 5, 1000}) {
      std::vector<std::atomic<int>> hits(static_cast<size_t>(count));
      std::atomic<int> bad_worker{0};
      const int workers = resolve_threads(threads);
      parallel_for(count, threads, [&](int i, int w) {
        ++hits[static_cast<size_t>(i)];
        if (w < 0 || w >= workers) ++bad_worker;
      });
      for (const auto& h : hits) EXPECT_EQ(h.load(), 1) << threads << " threads, " << count << " items";
      EXPECT_EQ(bad_worker.load(), 0);
    }
  }
  EXPECT_THROW(resolve_threads(-1), Error);
  EXPECT_GE(resolve_threads(0), 1);
}

TEST(ParallelFor, TheFirstExceptionStopsNewItemsAndIsRethrown) {
  // One worker: items run in order, and none after the one that threw.
  std::atomic<int> ran{0};
  EXPECT_THROW(parallel_for(10000, 1, [&](int i, int) {
    ++ran;
    if (i == 3) throw std::runtime_error("item 3");
  }), std::runtime_error);
  EXPECT_EQ(ran.load(), 4);
  // Several: the exception still comes back to the caller.
  EXPECT_THROW(parallel_for(100, 2, [&](int i, int) {
    if (i == 50) throw std::runtime_error("item 50");
  }), std::runtime_error);
  // The tick runs on the calling thread while the workers do.
  std::atomic<bool> release{false};
  int ticks = 0;
  parallel_for(1, 1, [&](int, int) { while (!release) {} }, [&] { if (++ticks >= 3) release = true; },
               std::chrono::milliseconds(1));
  EXPECT_GE(ticks, 3);
}

}  // namespace
}  // namespace saga
