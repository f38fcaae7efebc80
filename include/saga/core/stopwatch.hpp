#pragma once
// Milliseconds since a steady-clock instant: what every planner's latency is measured with.
#include <chrono>

namespace saga {

inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace saga
