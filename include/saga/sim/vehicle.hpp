#pragma once
// The simulated vehicle of an episode: the quadrotor model under the SO3 controller, or an ideal
// vehicle that follows the reference exactly (differentially flat attitude), with odometry at its
// own rate with the errors of a visual-inertial estimator: white noise, a slowly drifting bias and
// a delay. What a real vehicle's controller and state estimator are to saga::plan::Pilot (the
// controller flies on the true state unless OdometryConfig::controller_on_estimate).
#include <deque>
#include <functional>
#include <string>

#include "saga/core/random.hpp"
#include "saga/core/types.hpp"
#include "saga/plan/flight/pilot.hpp"
#include "saga/sim/quadrotor.hpp"
#include "saga/world/world.hpp"

namespace saga::sim {

struct OdometryConfig {
  double rate_hz = 100.0;
  double position_sigma_m = 0.0;       // white noise of each sample, per axis
  double velocity_sigma_mps = 0.0;
  double position_bias_walk_m = 0.0;   // the bias's random walk, per axis: its sigma grows by this per sqrt(s)
  double velocity_bias_walk_mps = 0.0;
  double delay_s = 0.0;                // a sample says where the vehicle was this long before it is read
  bool controller_on_estimate = false; // the SO3 controller flies on these samples (a vehicle's), not the
                                       // true state (attitude and rates stay true: the IMU's); the
                                       // ideal vehicle follows its reference in truth either way

  void validate(const std::string& prefix = "sensors.vio.") const;  // names prefix + KEY
};

class SimulatedVehicle {
 public:
  // At rest at `start` with heading `yaw_rad`; `ideal`: follow the reference exactly. `odometry_seed`
  // seeds the odometry's noise.
  SimulatedVehicle(bool ideal, const QuadrotorParams& params, const ControllerGains& gains,
                   const OdometryConfig& odometry, std::uint64_t odometry_seed, const Vec3& start, double yaw_rad);

  Vec3 position() const;  // true, world
  Vec3 velocity() const;
  Mat3 attitude() const;  // R_wb
  // The last odometry sample: the state delay_s ago, position and velocity with the bias and the
  // noise, acceleration as it was.
  const plan::VehicleState& odometry() const { return odometry_; }

  // Flies `reference` (the command at a time, yaw set by the caller) from `t` to `t + dt` at
  // `yaw_rad`, in substeps of the model's integration step; true when it comes within
  // `collision_m` of an obstacle of `world` (checked at every substep, where the flight stops).
  bool advance(const std::function<TrackingCommand(double)>& reference, double t, double dt, double yaw_rad,
               const world::World& world, double collision_m);

  // A push: the velocity changes by `dv` (world) at once, as a gust or a knock would. Throws for
  // the ideal vehicle, which follows its reference exactly.
  void push(const Vec3& dv);

 private:
  void sample_odometry(double t, const Vec3& p, const Vec3& v, const Vec3& a);

  bool ideal_;                   // follows the reference exactly
  QuadrotorParams params_;       // the model
  So3Controller controller_;     // its position controller
  Quadrotor quad_;               // its state (SO3 mode)
  Vec3 ideal_p_, ideal_v_ = Vec3::Zero(), ideal_a_ = Vec3::Zero();  // the ideal vehicle's state
  Mat3 ideal_R_;                 // and attitude
  OdometryConfig odometry_config_;
  Rng odometry_rng_;
  double next_odometry_s_ = 0.0;  // when the next sample is taken
  plan::VehicleState odometry_;   // the last sample
  Vec3 position_bias_ = Vec3::Zero(), velocity_bias_ = Vec3::Zero();  // the drift so far
  struct Past {
    double t;
    plan::VehicleState state;
  };
  std::deque<Past> past_;  // with a delay: the true states of the last delay_s, oldest first
};

}  // namespace saga::sim
