#pragma once
// The receding-horizon loop's planning side, the same on a vehicle as in the simulator: a plan
// per depth frame, the new trajectory replacing the current one, commands sampled from it at the
// control rate with the yaw of saga/plan/flight/yaw_policy.hpp. The vehicle's side (sensors, the
// position controller) calls it; saga::sim::run_episode is one such caller.
//
// Per depth frame: frame_due(t), then replan(...) with the state to plan from, which
// start_state() picks from the reference, reference(t), and the odometry. Per control tick:
// command(t, ...). When a plan fails the
// vehicle keeps the current trajectory, and holds its end point at rest once that runs out.
#include <deque>
#include <limits>
#include <optional>
#include <string>

#include "saga/core/trajectory.hpp"
#include "saga/core/types.hpp"
#include "saga/plan/flight/yaw_policy.hpp"
#include "saga/plan/planner.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/world.hpp"

namespace saga::plan {

// When the next depth frame is planned on: every 1 / rate_hz s from t = 0.
class ReplanClock {
 public:
  explicit ReplanClock(double rate_hz);
  // Whether a frame is due at `t` (s); if so the next one is scheduled.
  bool due(double t);

 private:
  double period_s_;  // 1 / rate
  double next_s_ = 0.0;  // when the next frame is due
};

// A body-frame trajectory flown from where and when it was planned.
struct FlownTrajectory {
  Trajectory body;               // from the vehicle at its t = 0, body frame
  Mat3 R_wb = Mat3::Identity();  // the attitude it was planned in
  Vec3 origin = Vec3::Zero();    // the world position it starts at
  double t0 = 0.0;               // the time it starts at

  // The command at time t (yaw left 0); past the end, the end point at rest.
  TrackingCommand sample(double t) const;
};

// The state a plan starts from, world frame.
struct VehicleState {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 acceleration = Vec3::Zero();
};

// Where a plan starts (episode.plan_from; the ROS node's ~plan_from).
// - kReference: the reference at the frame's time, the trajectory being flown (saga eval's
//   default; what YOPO advises with a position controller). The controller's feedback closes the
//   gap to the vehicle; a vehicle pushed far off its reference is not noticed.
// - kOdometry: the measured position and velocity. Each plan restarts from where the vehicle
//   is, so the tracking lag is planned into every new trajectory and the controller's
//   position and velocity feedback never acts (at 30 Hz the vehicle drifts off its plans).
// - kReanchor: the reference while the measurement stays within reanchor_position_m and
//   reanchor_velocity_mps of it, the measurement once it leaves that bound (as Fast-planner's
//   and Ego-planner's replanning start from their trajectory and re-initialise from odometry
//   only when they must). The next plans then start from the new reference.
enum class PlanFrom { kReference, kOdometry, kReanchor };
const char* to_string(PlanFrom p);
// Throws naming `key` and the three names.
PlanFrom parse_plan_from(const std::string& s, const std::string& key = "episode.plan_from");

struct StartPolicy {
  PlanFrom from = PlanFrom::kReference;
  double reanchor_position_m = 0.5;    // kReanchor: |p_measured - p_reference| beyond which
  double reanchor_velocity_mps = 1.0;  // or |v_measured - v_reference| beyond which the measurement is used
  // Throws saga::Error naming `prefix`KEY (episode.KEY, ~KEY) and its range.
  void validate(const std::string& prefix = "episode.") const;
};

// The state the next plan starts from, and whether it is the measurement's.
struct StartState {
  VehicleState state;
  bool measured = false;
};
StartState start_state(const StartPolicy& policy, const TrackingCommand& reference, const VehicleState& measured);

class Pilot {
 public:
  // Hovers at `start` with heading `yaw_rad` until the first plan. Calls planner.reset(): a new flight.
  Pilot(Planner& planner, const YawConfig& yaw, const Vec3& start, double yaw_rad);

  // The reference at `t`: the current trajectory (or a later plan whose commands have arrived by
  // `t`), or the hover point before the first plan (yaw is the current one).
  TrackingCommand reference(double t) const;
  // The newest plan's reference at `t`, its commands arrived or not: what the planning side knows
  // it asked for, where the next plan starts from (the same as reference(t) without a delay).
  TrackingCommand latest(double t) const;

  // Plans on a depth frame from `from` (world) with the vehicle's attitude `R_wb` towards
  // `goal` (world), at time `t`; `world` is the simulator's, for the privileged planners only
  // (null on a vehicle). An ok plan is flown from `t`. nullopt when the goal is at the vehicle
  // (nothing to plan). `command_delay_s` > 0: the plan's commands reach the vehicle that long
  // later (a link's latency): until then the current trajectory is flown, then the new one from
  // where it is by then. Throws what the planner throws for invalid input.
  std::optional<PlanResult> replan(double t, const world::DepthImage& depth, const VehicleState& from, const Mat3& R_wb,
                                   const Vec3& goal, const world::World* world = nullptr, double command_delay_s = 0.0);

  // The command at `t`: the reference, with the yaw stepped `dt` towards its target from the
  // vehicle at `position` towards `goal` (world).
  TrackingCommand command(double t, const Vec3& position, const Vec3& goal, double dt);

  double yaw() const { return yaw_.yaw(); }
  bool flying() const { return trajectory_.has_value(); }

 private:
  Planner& planner_;                          // the flight's planner stack
  YawController yaw_;                         // where the vehicle looks
  TrackingCommand hold_;                      // before the first plan: hover here
  std::optional<FlownTrajectory> trajectory_;  // the trajectory being flown
  struct Pending {
    double arrives_s;            // its commands reach the vehicle
    FlownTrajectory trajectory;
    double look_yaw_rad;
    Vec3 steer_goal_world;  // the plan's steer goal (world), NaN when none
  };
  Vec3 steer_goal_world_ = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());  // of the plan flown
  std::deque<Pending> pending_;  // plans made but not yet arrived, oldest first
};

}  // namespace saga::plan
