#include "saga/plan/flight/yaw_policy.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"

namespace saga::plan {

namespace {
double wrap(double a) { return std::remainder(a, 2.0 * kPi); }
}  // namespace

const char* to_string(YawPolicy p) { return p == YawPolicy::kYopo ? "yopo" : "blend"; }

YawPolicy parse_yaw_policy(const std::string& s) {
  if (s == "yopo") return YawPolicy::kYopo;
  if (s == "blend") return YawPolicy::kBlend;
  throw error("episode.yaw_policy must be yopo or blend, got '", s, "'");
}

void YawConfig::validate() const {
  if (!(rate_limit_rps > 0) || !std::isfinite(rate_limit_rps))
    throw error("episode.yaw_rate_limit_rps must be > 0, got ", rate_limit_rps);
  if (!(goal_yaw_weight >= 0 && goal_yaw_weight <= 1))
    throw error("episode.goal_yaw_weight must be in [0, 1], got ", goal_yaw_weight);
  if (!(max_yaw_from_velocity_deg >= 0 && max_yaw_from_velocity_deg <= 180))
    throw error("episode.max_yaw_from_velocity_deg must be in [0, 180] (180 = no limit), got ", max_yaw_from_velocity_deg);
}

std::optional<double> yaw_heading_target(const YawConfig& cfg, double yaw, const Vec3& velocity, const Vec3& to_goal) {
  const Vec3 g(to_goal.x(), to_goal.y(), 0.0), v(velocity.x(), velocity.y(), 0.0);
  const bool moving = v.norm() > 0.1;
  Vec3 dir = Vec3::Zero();
  if (cfg.policy == YawPolicy::kYopo) {
    if (g.norm() > 1e-9) {
      const double dpsi = std::remainder(std::atan2(g.y(), g.x()) - yaw, 2.0 * kPi);
      dir = 6.0 * std::abs(dpsi) / kPi * g.normalized();
    }
    if (moving) dir += v.normalized();
  } else {
    // As the first yaw policy did, to the last bit: the goal's share first, the velocity's added.
    dir = cfg.goal_yaw_weight * g.normalized();
    if (moving) dir += (1.0 - cfg.goal_yaw_weight) * v.normalized();
  }
  if (!(dir.head<2>().norm() > 1e-6)) return std::nullopt;
  return std::atan2(dir.y(), dir.x());
}

YawController::YawController(const YawConfig& config, double yaw_rad) : config_(config), yaw_(yaw_rad) {
  config_.validate();
  if (!std::isfinite(yaw_rad)) throw error("initial yaw must be finite, got ", yaw_rad);
}

bool YawController::look_reached() const { return std::abs(wrap(*look_ - yaw_)) < 1e-6; }

void YawController::on_plan(double look_yaw_rad) {
  if (!std::isfinite(look_yaw_rad)) {
    // With look_until_reached a turn once begun is finished first.
    if (!config_.look_until_reached || !look_ || look_reached()) look_.reset();
  } else if (!look_ || look_reached()) {
    look_ = wrap(yaw_ + look_yaw_rad);  // reached (or none yet): look further, by this frame
  }
}

double YawController::step(const Vec3& command_velocity, const Vec3& to_goal, double dt) {
  const bool moving = command_velocity.head<2>().norm() > 0.1;
  const std::optional<double> heading = yaw_heading_target(config_, yaw_, command_velocity, to_goal);
  if (!look_ && !heading) return yaw_;
  double target = look_ ? *look_ : *heading;
  if (!look_ && moving && config_.max_yaw_from_velocity_deg < 180) {
    const double along = std::atan2(command_velocity.y(), command_velocity.x());
    const double off = deg2rad(config_.max_yaw_from_velocity_deg);
    target = wrap(along + std::clamp(wrap(target - along), -off, off));
  }
  const double limit = config_.rate_limit_rps * dt;
  yaw_ = wrap(yaw_ + std::clamp(wrap(target - yaw_), -limit, limit));
  return yaw_;
}

}  // namespace saga::plan
