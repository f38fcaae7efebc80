#include "saga/core/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"

namespace saga {

Trajectory::Trajectory(const UniformBspline& b, double t0) : v_(SplineTail{b, t0}) {
  if (!(t0 >= 0.0 && t0 <= b.duration())) throw error("a B-spline's tail must start within it, got t0 = ", t0, " s of ", b.duration());
}

const Quintic& Trajectory::quintic() const {
  const Quintic* q = std::get_if<Quintic>(&v_);
  if (q == nullptr) throw error("this trajectory is a B-spline, not a quintic");
  return *q;
}

double Trajectory::duration() const {
  if (const Quintic* q = std::get_if<Quintic>(&v_)) return q->duration();
  const SplineTail& s = std::get<SplineTail>(v_);
  return s.spline.duration() - s.t0;
}

Vec3 Trajectory::position(double t) const {
  if (const Quintic* q = std::get_if<Quintic>(&v_)) return q->position(t);
  const SplineTail& s = std::get<SplineTail>(v_);
  return s.spline.position(s.t0 + t);
}

Vec3 Trajectory::velocity(double t) const {
  if (const Quintic* q = std::get_if<Quintic>(&v_)) return q->velocity(t);
  const SplineTail& s = std::get<SplineTail>(v_);
  return s.spline.velocity(s.t0 + t);
}

Vec3 Trajectory::acceleration(double t) const {
  if (const Quintic* q = std::get_if<Quintic>(&v_)) return q->acceleration(t);
  const SplineTail& s = std::get<SplineTail>(v_);
  return s.spline.acceleration(s.t0 + t);
}

State Trajectory::state(double t) const {
  if (const Quintic* q = std::get_if<Quintic>(&v_)) return q->state(t);
  State st;
  st.position = position(t);
  st.velocity = velocity(t);
  st.acceleration = acceleration(t);
  return st;
}

}  // namespace saga
