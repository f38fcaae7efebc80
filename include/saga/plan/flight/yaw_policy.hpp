#pragma once
// Where the vehicle looks: its forward camera sees only what lies ahead, so the heading decides
// what the next frames show. The same on a vehicle as in the simulator: the policy's heading
// (YOPO's by default), a heading a planner asks for (PlanResult::look_yaw_rad), a yaw-rate limit.
#include <optional>
#include <string>

#include "saga/core/config.hpp"
#include "saga/core/types.hpp"

namespace saga::plan {

enum class YawPolicy {
  kYopo,   // along v_hat + w g_hat, w = 6 |dpsi| / pi (YOPO's)
  kBlend,  // along (1 - goal_yaw_weight) v_hat + goal_yaw_weight g_hat (the first policy)
};
const char* to_string(YawPolicy p);               // "yopo", "blend"
YawPolicy parse_yaw_policy(const std::string& s);  // throws saga::Error naming the choices

struct YawConfig {
  YawPolicy policy = YawPolicy::kYopo;
  double rate_limit_rps = 0.5 * kPi;       // the yaw rate never exceeds this
  double goal_yaw_weight = 0.5;            // kBlend: the goal's share
  double max_yaw_from_velocity_deg = 180;  // the policy's heading stays this near the velocity's (180 = no limit)
  bool look_until_reached = true;          // a heading asked for is held until reached (or until a plan asks none)

  void validate() const;  // throws saga::Error naming the bad field (as episode.KEY)
};

// The heading the yaw turns towards (rate-limited by YawController), from the current yaw, the
// reference velocity and the vector to the goal, both world frame (only x, y are used); nullopt
// when neither gives a direction. kYopo: dpsi is the goal's bearing from the current yaw, and
// v_hat = 0 below 0.1 m/s, so the heading turns harder towards a goal far off the axis.
std::optional<double> yaw_heading_target(const YawConfig& config, double yaw, const Vec3& velocity,
                                         const Vec3& to_goal);

// The yaw of one flight: call on_plan with every flown plan's look request, then step once per
// control tick.
class YawController {
 public:
  YawController(const YawConfig& config, double yaw_rad);

  // A flown plan asked to look `look_yaw_rad` aside (body frame, left positive), or NaN for none.
  void on_plan(double look_yaw_rad);
  // The yaw after `dt` s: towards the heading asked for, else the policy's (from the commanded
  // velocity and the vector to the goal, world frame), within the rate limit.
  double step(const Vec3& command_velocity, const Vec3& to_goal, double dt);
  double yaw() const { return yaw_; }

 private:
  bool look_reached() const;

  YawConfig config_;          // the policy and its limits
  double yaw_;                // rad, world
  std::optional<double> look_;  // the heading a plan asked for (world), until reached or dropped
};

}  // namespace saga::plan
