#include "saga/plan/flight/flight_config.hpp"

#include <string>

#include "saga/core/error.hpp"

namespace saga::plan {

void FlightConfig::validate() const {
  // Each value within what a flight can mean; a speed of 0.01 m/s would fly for hours with no
  // progress, a rate of 1e9 Hz would never end a second.
  const auto in = [](const char* key, double v, double lo, double hi, const char* unit) {
    if (!(v >= lo && v <= hi))
      throw error("episode.", key, ": ", v, " is out of range [", lo, ", ", hi, "]", unit);
  };
  in("max_speed_mps (the tested speed)", max_speed_mps, kMinFlightSpeedMps, kMaxFlightSpeedMps, " m/s");
  in("camera_rate_hz", camera_rate_hz, 1.0, 1000.0, " Hz");
  in("control_rate_hz", control_rate_hz, 1.0, 10000.0, " Hz");
  yaw.validate();
  start.validate("episode.");
}

FlightConfig read_flight_config(const Config& config) {
  FlightConfig c;
  std::string yaw_policy = to_string(c.yaw.policy);
  std::string plan_from = to_string(c.start.from);
  SectionReader(config.section("episode"), config.source() + ": episode")
      .field(kFlightKeys[0], c.max_speed_mps)
      .field(kFlightKeys[1], c.camera_rate_hz)
      .field(kFlightKeys[2], c.control_rate_hz)
      .field(kFlightKeys[3], plan_from)
      .field(kFlightKeys[4], c.start.reanchor_position_m)
      .field(kFlightKeys[5], c.start.reanchor_velocity_mps)
      .field(kFlightKeys[6], c.yaw.rate_limit_rps)
      .field(kFlightKeys[7], yaw_policy)
      .field(kFlightKeys[8], c.yaw.goal_yaw_weight)
      .field(kFlightKeys[9], c.yaw.max_yaw_from_velocity_deg)
      .field(kFlightKeys[10], c.yaw.look_until_reached);  // not finished: the section's other keys are the simulator's
  c.yaw.policy = parse_yaw_policy(yaw_policy);
  c.start.from = parse_plan_from(plan_from);
  c.validate();
  return c;
}

}  // namespace saga::plan
