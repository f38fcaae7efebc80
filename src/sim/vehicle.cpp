#include "saga/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"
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
  odometry_config_.validate();
  odometry_.position = start;
  past_.push_back({0.0, odometry_});
}

Vec3 SimulatedVehicle::position() const { return ideal_ ? ideal_p_ : quad_.state().position; }
Vec3 SimulatedVehicle::velocity() const { return ideal_ ? ideal_v_ : quad_.state().velocity; }
Mat3 SimulatedVehicle::attitude() const { return ideal_ ? ideal_R_ : quad_.state().R_wb; }

void OdometryConfig::validate(const std::string& prefix) const {
  require_in_range(prefix, "rate_hz", rate_hz, 1.0, 10000.0, " Hz");
  require_in_range(prefix, "position_sigma_m", position_sigma_m, 0.0, 10.0, " m");
  require_in_range(prefix, "velocity_sigma_mps", velocity_sigma_mps, 0.0, 10.0, " m/s");
  require_in_range(prefix, "position_bias_walk_m", position_bias_walk_m, 0.0, 10.0, " m per sqrt(s)");
  require_in_range(prefix, "velocity_bias_walk_mps", velocity_bias_walk_mps, 0.0, 10.0, " m/s per sqrt(s)");
  require_in_range(prefix, "delay_s", delay_s, 0.0, 1.0, " s");
}

void SimulatedVehicle::sample_odometry(double ts, const Vec3& p, const Vec3& v, const Vec3& a) {
  const OdometryConfig& c = odometry_config_;
  const plan::VehicleState now{p, v, a};
  if (c.delay_s > 0) {
    // Keep the newest state at least delay_s old (the one a sample reports) and everything after it.
    past_.push_back({ts, now});
    while (past_.size() > 1 && past_[1].t <= ts - c.delay_s + 1e-9) past_.pop_front();
  }
  Rng& rng = odometry_rng_;
  // One draw a statement, z, y, then x (GCC's order of the once-unsequenced arguments: the
  // flights made since fly again, and a clang build flies the same).
  const auto gauss = [&rng](double sigma) {
    const double z = rng.normal(0, sigma), y = rng.normal(0, sigma), x = rng.normal(0, sigma);
    return Vec3(x, y, z);
  };
  while (ts + 1e-9 >= next_odometry_s_) {
    const double period = 1.0 / c.rate_hz;
    next_odometry_s_ += period;
    // Draws in a fixed order, the bias only when it walks: a flight without drift draws as before.
    if (c.position_bias_walk_m > 0) position_bias_ += gauss(c.position_bias_walk_m * std::sqrt(period));
    if (c.velocity_bias_walk_mps > 0) velocity_bias_ += gauss(c.velocity_bias_walk_mps * std::sqrt(period));
    const plan::VehicleState& then = c.delay_s > 0 ? past_.front().state : now;
    odometry_.position = then.position + position_bias_ + gauss(c.position_sigma_m);
    odometry_.velocity = then.velocity + velocity_bias_ + gauss(c.velocity_sigma_mps);
    odometry_.acceleration = then.acceleration;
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
      QuadrotorState flown = quad_.state();  // what the controller flies on
      if (odometry_config_.controller_on_estimate) {
        flown.position = odometry_.position;
        flown.velocity = odometry_.velocity;
      }
      quad_.step(controller_.compute(flown, c), dt / substeps);
      sample_odometry(ts + dt / substeps, quad_.state().position, quad_.state().velocity, quad_.state().acceleration);
      collided = world.distance(quad_.state().position) < collision_m;
    }
  }
  return collided;
}

void SimulatedVehicle::push(const Vec3& dv) {
  if (!dv.allFinite()) throw error("a push must be finite, got (", dv.transpose(), ") m/s");
  if (ideal_)
    throw error("the ideal vehicle follows its reference exactly and cannot be pushed (episode.ideal_tracking)");
  quad_.mutable_state().velocity += dv;
}

}  // namespace saga::sim
