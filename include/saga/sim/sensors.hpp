#pragma once
// What the planner senses, as named profiles (the `sensors` configuration section). The truth
// flies and is scored (collisions, metrics); the planner sees only the sensed data:
// - depth: the active stereo camera's errors (camera.stereo, saga/world/stereo_depth.hpp);
// - odometry: a visual-inertial estimator's errors (white noise, a drifting bias, a delay) on what
//   the planner reads and on what the vehicle's position controller flies on;
// - latency: a frame reaches the planner late (exposure to plan, with jitter and spikes) or not at
//   all (dropped), and each plan's commands reach the vehicle late.
// Profiles: ideal (the paper's: none), d435 (depth), vio (odometry), latency, real (all three).
// Each part has its own key (profile | off | on) to switch it alone. Parameters and their sources:
// docs/reference.md.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "saga/core/config.hpp"
#include "saga/core/random.hpp"
#include "saga/sim/vehicle.hpp"
#include "saga/world/camera.hpp"

namespace saga::sim {

// The delays between a depth frame's exposure and the vehicle acting on its plan.
struct LatencyConfig {
  bool enabled = false;
  double exposure_to_plan_s = 0.018;  // the frame reaches the planner: N(this, sigma), at least min
  double exposure_sigma_s = 0.003;
  double exposure_min_s = 0.010;
  double transfer_s = 0.004;          // plus this, always
  double spike_probability = 0.005;   // a frame is this often held up further, U(spike_min, spike_max)
  double spike_min_s = 0.020;
  double spike_max_s = 0.060;
  double drop_probability = 0.005;    // a frame never reaches the planner
  double command_delay_s = 0.020;     // a plan's commands reach the vehicle this long after it is made

  void validate(const std::string& prefix = "sensors.latency_model.") const;  // names prefix + KEY
  // A frame's delay from exposure to the planner (s; 0 when not enabled, nothing drawn), or
  // nullopt when it is dropped. Draws in a fixed order from `rng`.
  std::optional<double> frame_delay(Rng& rng) const;
};

// The vio part's built-in model (configs/default.yaml's sensors.vio): 1 cm and 3 cm/s of white
// noise at 100 Hz, a drift of about 0.15 m and 0.05 m/s after 25 s, 10 ms late; the controller
// flies on it.
inline OdometryConfig default_vio() {
  OdometryConfig o;
  o.rate_hz = 100.0;
  o.position_sigma_m = 0.01;
  o.velocity_sigma_mps = 0.03;
  o.position_bias_walk_m = 0.03;
  o.velocity_bias_walk_mps = 0.01;
  o.delay_s = 0.01;
  o.controller_on_estimate = true;
  return o;
}

struct SensorsConfig {
  std::string profile = "ideal";
  bool depth = false;     // the stereo camera model on every depth frame
  bool odometry = false;  // `vio` below is the odometry, and the controller flies on it
  bool latency = false;   // `latency` below
  OdometryConfig vio = default_vio();  // the odometry of the vio part
  LatencyConfig delays;   // the latency part's model (enabled when the part is on)
};

// Depth frames on their way to the planner under a latency model: each is queued at its exposure
// with its arrival time, in order (one held up holds up the next, as through a serial pipeline),
// or dropped; without latency it arrives at once. The simulator's and the ROS sim node's.
class FrameQueue {
 public:
  FrameQueue(const LatencyConfig& latency, std::uint64_t seed) : latency_(latency), rng_(seed) {}
  // A frame exposed at `t`; false when it is dropped.
  bool expose(double t, world::DepthImage frame);
  // The oldest frame that has arrived by `t` and its arrival time, taken off the queue; nullopt if none.
  std::optional<std::pair<double, world::DepthImage>> arrived(double t);

 private:
  LatencyConfig latency_;
  Rng rng_;
  double last_ready_s_ = 0.0;  // when the newest queued frame arrives
  std::deque<std::pair<double, world::DepthImage>> frames_;
};

// The `sensors` section, the parts resolved from the profile and their own keys. Throws naming the
// key, the value and what is accepted.
SensorsConfig read_sensors(const Config& config);

}  // namespace saga::sim
