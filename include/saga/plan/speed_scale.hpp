#pragma once
// The lattice planners' time scaling to the flight's speed.
#include "saga/core/decode.hpp"

namespace saga::plan {

// A flight at another speed than the training speed (YOPO's time scaling, docs/reference.md): speeds x r,
// accelerations x r^2, durations / r, with r = speed / training speed. Computed once, by the
// builder (saga/plan/stack/flight_stack.hpp), for every part of a planner stack.
struct SpeedScale {
  double ratio = 1.0;
  MotionLimits limits;  // the training limits scaled to the flight

  // `speed_mps` 0 = the training speed; throws saga::Error for a negative or non-finite speed.
  static SpeedScale of(const MotionLimits& trained, double speed_mps);
};

}  // namespace saga::plan
