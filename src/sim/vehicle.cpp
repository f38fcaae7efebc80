#include "saga/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/frames.hpp"

namespace saga::sim {

namespace {

// Attitude of the ideal vehicle: thrust along a + g, heading from yaw (differential flatness).
Mat3 flat_attitude(const Vec3& acceleration, double yaw) {
  const Vec3 b3 = (acceleration + Vec3(0, 0, kGravity)).normalized();
  Vec3 b2 = b3.cross(Vec3(std::cos(yaw), std::sin(yaw), 0.0));
  if (b2.norm() < 1e-6) b2 = Vec3::UnitY();
  b2.normalize();
  Mat3 R;
  R.col(0) = b2.cross(b3);
  R.col(1) = b2;
  R.col(2) = b3;
  return R;
}

}  // namespace

SimulatedVehicle::SimulatedVehicle(bool ideal, const QuadrotorParams& params, const ControllerGains& gains,
                                   const OdometryConfig& odometry, std::uint64_t odometry_seed, const Vec3& start,
                                   double yaw_rad)
    : ideal_(ideal),
      params_(params),
      controller_(params, gains),
      quad_(params, Quadrotor::hovering_at(start, yaw_rad, params)),
      ideal_p_(start),
      ideal_R_(rot_z(yaw_rad)),
      odometry_config_(odometry),
      odometry_rng_(odometry_seed) {
  odometry_.position = start;
}

Vec3 SimulatedVehicle::position() const { return ideal_ ? ideal_p_ : quad_.state().position; }
Vec3 SimulatedVehicle::velocity() const { return ideal_ ? ideal_v_ : quad_.state().velocity; }
Mat3 SimulatedVehicle::attitude() const { return ideal_ ? ideal_R_ : quad_.state().R_wb; }

void SimulatedVehicle::sample_odometry(double ts, const Vec3& p, const Vec3& v, const Vec3& a) {
  const double sp = odometry_config_.position_sigma_m, sv = odometry_config_.velocity_sigma_mps;
  Rng& rng = odometry_rng_;
  while (ts + 1e-9 >= next_odometry_s_) {
    next_odometry_s_ += 1.0 / odometry_config_.rate_hz;
    odometry_.position = p + Vec3(rng.normal(0, sp), rng.normal(0, sp), rng.normal(0, sp));
    odometry_.velocity = v + Vec3(rng.normal(0, sv), rng.normal(0, sv), rng.normal(0, sv));
    odometry_.acceleration = a;
  }
}

bool SimulatedVehicle::advance(const std::function<TrackingCommand(double)>& reference, double t, double dt,
                               double yaw_rad, const world::World& world, double collision_m) {
  const int substeps = std::max(1, static_cast<int>(std::lround(dt / params_.integration_dt_s)));
  bool collided = false;
  if (ideal_) {
    for (int s = 1; s <= substeps && !collided; ++s) {
      const double ts = t + dt * s / substeps;
      const TrackingCommand c = reference(ts);
      ideal_p_ = c.position;
      ideal_v_ = c.velocity;
      ideal_a_ = c.acceleration;
      sample_odometry(ts, ideal_p_, ideal_v_, ideal_a_);
      collided = world.distance(ideal_p_) < collision_m;
    }
    ideal_R_ = flat_attitude(ideal_a_, yaw_rad);
  } else {
    for (int s = 0; s < substeps && !collided; ++s) {
      const double ts = t + dt * s / substeps;
      TrackingCommand c = reference(ts);
      c.yaw_rad = yaw_rad;
      quad_.step(controller_.compute(quad_.state(), c), dt / substeps);
      sample_odometry(ts + dt / substeps, quad_.state().position, quad_.state().velocity, quad_.state().acceleration);
      collided = world.distance(quad_.state().position) < collision_m;
    }
  }
  return collided;
}

}  // namespace saga::sim
