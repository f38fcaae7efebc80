#include "saga/plan/flight/pilot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

const char* to_string(PlanFrom p) {
  switch (p) {
    case PlanFrom::kReference: return "reference";
    case PlanFrom::kOdometry: return "odometry";
    case PlanFrom::kReanchor: return "reanchor";
  }
  return "reference";
}

PlanFrom parse_plan_from(const std::string& s, const std::string& key) {
  for (const PlanFrom p : {PlanFrom::kReference, PlanFrom::kOdometry, PlanFrom::kReanchor})
    if (s == to_string(p)) return p;
  throw error(key, " must be reference, odometry or reanchor, got '", s, "'");
}

void StartPolicy::validate(const std::string& prefix) const {
  const auto in = [&prefix](const char* key, double v, const char* unit) {
    if (!(v > 0 && v <= 100)) throw error(prefix, key, " must be in (0, 100] ", unit, ", got ", v);
  };
  in("reanchor_position_m", reanchor_position_m, "m");
  in("reanchor_velocity_mps", reanchor_velocity_mps, "m/s");
}

StartState start_state(const StartPolicy& policy, const TrackingCommand& reference, const VehicleState& measured) {
  const VehicleState ref{reference.position, reference.velocity, reference.acceleration};
  switch (policy.from) {
    case PlanFrom::kReference: return {ref, false};
    case PlanFrom::kOdometry: return {measured, true};
    case PlanFrom::kReanchor: {
      const bool off = !((measured.position - ref.position).norm() <= policy.reanchor_position_m &&
                         (measured.velocity - ref.velocity).norm() <= policy.reanchor_velocity_mps);
      return off ? StartState{measured, true} : StartState{ref, false};
    }
  }
  return {ref, false};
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

namespace {

// Whether `traj` is finite at its start, end and three points between (a polynomial that
// overflows does so towards its end).
bool flyable(const Trajectory& traj) {
  const double T = traj.duration();
  if (!std::isfinite(T)) return false;
  for (const double f : {0.0, 0.25, 0.5, 0.75, 1.0})
    if (!traj.state(f * T).position.allFinite() || !traj.state(f * T).velocity.allFinite() ||
        !traj.state(f * T).acceleration.allFinite())
      return false;
  return true;
}

}  // namespace

TrackingCommand Pilot::latest(double t) const {
  return pending_.empty() ? reference(t) : pending_.back().trajectory.sample(t);
}

TrackingCommand Pilot::reference(double t) const {
  for (auto it = pending_.rbegin(); it != pending_.rend(); ++it)
    if (it->arrives_s <= t + 1e-9) return it->trajectory.sample(t);
  return trajectory_ ? trajectory_->sample(t) : hold_;
}

std::optional<PlanResult> Pilot::replan(double t, const world::DepthImage& depth, const VehicleState& from,
                                        const Mat3& R_wb, const Vec3& goal, const world::World* world,
                                        double command_delay_s) {
  if (!(command_delay_s >= 0.0 && command_delay_s <= 1.0))
    throw error("a plan's command delay must be in [0, 1] s, got ", command_delay_s);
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
  // A trajectory that is not finite would fly the vehicle into NaN: the planner failed.
  if (r.status == PlanStatus::kOk && !flyable(r.best().trajectory)) {
    r.status = PlanStatus::kPlannerError;
    r.error = planner_.name() + " returned a trajectory that is not finite (NaN or inf)";
  }
  if (r.status == PlanStatus::kOk) {
    const FlownTrajectory flown{r.best().trajectory, R_wb, from.position, t};
    const Vec3 steer = r.steer_goal_body.allFinite() ? Vec3(from.position + R_wb * r.steer_goal_body)
                                                     : Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    if (command_delay_s > 0.0) {
      pending_.push_back({t + command_delay_s, flown, r.look_yaw_rad, steer});
    } else {
      pending_.clear();  // arrives now, after every plan still on its way
      trajectory_ = flown;
      yaw_.on_plan(r.look_yaw_rad);
      steer_goal_world_ = steer;
    }
  }
  return r;
}

TrackingCommand Pilot::command(double t, const Vec3& position, const Vec3& goal, double dt) {
  while (!pending_.empty() && pending_.front().arrives_s <= t + 1e-9) {
    trajectory_ = pending_.front().trajectory;
    yaw_.on_plan(pending_.front().look_yaw_rad);
    steer_goal_world_ = pending_.front().steer_goal_world;
    pending_.pop_front();
  }
  TrackingCommand cmd = reference(t);
  // The heading faces the goal the flown plan steered towards (the guide's), else the goal.
  const Vec3 to_goal = steer_goal_world_.allFinite() ? Vec3(steer_goal_world_ - position) : Vec3(goal - position);
  cmd.yaw_rad = yaw_.step(cmd.velocity, to_goal, dt);
  return cmd;
}

}  // namespace saga::plan
