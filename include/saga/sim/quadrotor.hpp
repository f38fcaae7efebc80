#pragma once
// Quadrotor rigid-body dynamics with first-order motor lag and quadratic drag (docs/reference.md,
// the simulator: the so3 simulator's vehicle), and the SO3 geometric controller of Lee et al. that
// tracks position / velocity / acceleration / yaw commands. World frame z up; body x forward.
#include "saga/core/config.hpp"
#include "saga/core/types.hpp"

namespace saga::sim {

struct QuadrotorParams {
  double mass_kg = 0.98;
  Vec3 inertia = Vec3(2.64e-3, 2.64e-3, 4.96e-3);  // kg m^2, principal axes of the body
  double arm_m = 0.26;
  double motor_time_constant_s = 1.0 / 30.0;     // first-order lag of thrust and torques
  double drag_coefficient = 0.1 * kPi * 0.26 * 0.26;  // N / (m/s)^2: F_drag = -k |v| v
  double max_thrust_n = 4.0 * 0.98 * kGravity;   // total; commands are clamped to [0, max]
  double max_torque_nm = 0.5;                    // per axis
  double integration_dt_s = 1e-3;                // 1 kHz

  void validate() const;
};

QuadrotorParams read_quadrotor_params(const Config& config);

struct Wrench {
  double thrust_n = 0.0;          // along body z
  Vec3 torque_nm = Vec3::Zero();  // body frame
};

struct QuadrotorState {
  Vec3 position = Vec3::Zero();  // m, world
  Vec3 velocity = Vec3::Zero();  // m/s, world
  Mat3 R_wb = Mat3::Identity();  // attitude
  Vec3 omega_body = Vec3::Zero();  // rad/s
  Wrench actual;                 // the motors' current (lagged) output
  Vec3 acceleration = Vec3::Zero();  // m/s^2, world, from the last step
};

class Quadrotor {
 public:
  explicit Quadrotor(const QuadrotorParams& params = {}, const QuadrotorState& initial = {});
  // Advances by `duration_s` holding `command`, in steps of params.integration_dt_s (midpoint).
  void step(const Wrench& command, double duration_s);
  const QuadrotorState& state() const { return state_; }
  QuadrotorState& mutable_state() { return state_; }
  const QuadrotorParams& params() const { return params_; }
  // Hover at a position: the wrench that holds it, already reached by the motors.
  static QuadrotorState hovering_at(const Vec3& position, double yaw_rad, const QuadrotorParams& params);

 private:
  QuadrotorParams params_;
  QuadrotorState state_;
};

struct ControllerGains {
  Vec3 kx = Vec3(5.7, 5.7, 6.2);    // N/m
  Vec3 kv = Vec3(3.4, 3.4, 4.0);    // N s/m
  Vec3 kR = Vec3(1.0, 1.0, 1.0);    // N m/rad
  Vec3 kOm = Vec3(0.07, 0.07, 0.1); // N m s/rad
};

ControllerGains read_controller_gains(const Config& config);


class So3Controller {
 public:
  So3Controller(const QuadrotorParams& params, const ControllerGains& gains = {});
  Wrench compute(const QuadrotorState& state, const TrackingCommand& command) const;

 private:
  QuadrotorParams params_;
  ControllerGains gains_;
};

// so(3) helpers.
Mat3 hat(const Vec3& w);
Vec3 vee(const Mat3& S);
Mat3 exp_so3(const Vec3& w);

}  // namespace saga::sim
