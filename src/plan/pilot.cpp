#include "saga/plan/pilot.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"

namespace saga::plan {

ReplanClock::ReplanClock(double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) throw error("the replanning rate must be > 0 Hz, got ", rate_hz);
  period_s_ = 1.0 / rate_hz;
}

bool ReplanClock::due(double t) {
  if (t + 1e-9 < next_s_) return false;
  next_s_ += period_s_;
  return true;
}

TrackingCommand FlownTrajectory::sample(double t) const {
  TrackingCommand c;
  const double tau = std::min(t - t0, body.duration());
  c.position = origin + R_wb * body.position(tau);
  if (t - t0 <= body.duration()) {
    c.velocity = R_wb * body.velocity(tau);
    c.acceleration = R_wb * body.acceleration(tau);
  }  // past the end: hold the last point at rest (brake)
  return c;
}

Pilot::Pilot(Planner& planner, const YawConfig& yaw, const Vec3& start, double yaw_rad)
    : planner_(planner), yaw_(yaw, yaw_rad) {
  if (!start.allFinite()) throw error("the flight's start must be finite, got (", start.transpose(), ")");
  hold_.position = start;
  hold_.yaw_rad = yaw_rad;
  planner_.reset();  // a new flight: nothing remembered from the last one
}

TrackingCommand Pilot::reference(double t) const { return trajectory_ ? trajectory_->sample(t) : hold_; }

std::optional<PlanResult> Pilot::replan(double t, const world::DepthImage& depth, const VehicleState& from,
                                        const Mat3& R_wb, const Vec3& goal, const world::World* world) {
  PlanRequest req;
  req.depth = &depth;
  req.velocity_body = R_wb.transpose() * from.velocity;
  req.accel_body = R_wb.transpose() * from.acceleration;
  req.goal_body = R_wb.transpose() * (goal - from.position);
  req.position_world = from.position;
  req.R_wb = R_wb;
  req.time_s = t;
  req.world = world;
  if (!(req.goal_body.norm() > 1e-3)) return std::nullopt;
  PlanResult r = planner_.plan(req);
  if (r.status == PlanStatus::kOk) {
    trajectory_ = FlownTrajectory{r.best().trajectory, R_wb, from.position, t};
    yaw_.on_plan(r.look_yaw_rad);
  }
  return r;
}

TrackingCommand Pilot::command(double t, const Vec3& position, const Vec3& goal, double dt) {
  TrackingCommand cmd = reference(t);
  cmd.yaw_rad = yaw_.step(cmd.velocity, goal - position, dt);
  return cmd;
}

}  // namespace saga::plan
