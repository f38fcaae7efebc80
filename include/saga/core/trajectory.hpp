#pragma once
// What a planner hands the vehicle: a quintic (the learned planners, the expert and every
// manoeuvre) or a uniform cubic B-spline (the classical planners), from t = 0. The flight stack
// samples it the same way whichever it is.
#include <variant>

#include "saga/core/bspline.hpp"
#include "saga/core/quintic.hpp"
#include "saga/core/types.hpp"

namespace saga {

// A B-spline flown from time `t0` of its own clock on: time t of the trajectory is t0 + t of the
// spline (a planner that keeps flying its spline hands on the rest of it).
struct SplineTail {
  UniformBspline spline;
  double t0 = 0.0;
};

class Trajectory {
 public:
  Trajectory() = default;
  Trajectory(const Quintic& q) : v_(q) {}  // NOLINT: a quintic is a trajectory
  Trajectory(const UniformBspline& b, double t0 = 0.0);

  bool is_quintic() const { return std::holds_alternative<Quintic>(v_); }
  // The quintic; throws saga::Error for a B-spline (code that needs a quintic's closed forms).
  const Quintic& quintic() const;
  const SplineTail* spline() const { return std::get_if<SplineTail>(&v_); }

  double duration() const;
  Vec3 position(double t) const;
  Vec3 velocity(double t) const;
  Vec3 acceleration(double t) const;
  State state(double t) const;

 private:
  std::variant<Quintic, SplineTail> v_;
};

}  // namespace saga
