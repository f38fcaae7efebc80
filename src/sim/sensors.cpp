#include "saga/sim/sensors.hpp"

#include <algorithm>
#include <array>

#include "saga/core/error.hpp"

namespace saga::sim {

namespace {

constexpr const char* kProfiles[] = {"ideal", "d435", "vio", "latency", "real", nullptr};

// A part's key: profile (what the profile says), off or on.
bool part(const std::string& value, bool from_profile, const std::string& key) {
  if (value == "profile") return from_profile;
  if (value == "on") return true;
  if (value == "off") return false;
  throw error(key, " must be profile, on or off, got '", value, "'");
}

}  // namespace

void LatencyConfig::validate(const std::string& prefix) const {
  require_in_range(prefix, "exposure_to_plan_s", exposure_to_plan_s, 0.0, 1.0, " s");
  require_in_range(prefix, "exposure_sigma_s", exposure_sigma_s, 0.0, 1.0, " s");
  require_in_range(prefix, "exposure_min_s", exposure_min_s, 0.0, 1.0, " s");
  require_in_range(prefix, "transfer_s", transfer_s, 0.0, 1.0, " s");
  require_in_range(prefix, "spike_probability", spike_probability, 0.0, 1.0);
  require_in_range(prefix, "spike_min_s", spike_min_s, 0.0, 1.0, " s");
  require_in_range(prefix, "spike_max_s", spike_max_s, spike_min_s, 1.0, " s (and >= spike_min_s)");
  require_in_range(prefix, "drop_probability", drop_probability, 0.0, 0.9);
  require_in_range(prefix, "command_delay_s", command_delay_s, 0.0, 1.0, " s");
}

std::optional<double> LatencyConfig::frame_delay(Rng& rng) const {
  if (!enabled) return 0.0;
  if (rng.uniform() < drop_probability) return std::nullopt;
  double d = std::max(exposure_min_s, rng.normal(exposure_to_plan_s, exposure_sigma_s)) + transfer_s;
  if (rng.uniform() < spike_probability) d += rng.uniform(spike_min_s, spike_max_s);
  return d;
}

bool FrameQueue::expose(double t, world::DepthImage frame) {
  const std::optional<double> delay = latency_.frame_delay(rng_);
  if (!delay) return false;
  last_ready_s_ = std::max(last_ready_s_, t + *delay);
  frames_.emplace_back(last_ready_s_, std::move(frame));
  return true;
}

std::optional<std::pair<double, world::DepthImage>> FrameQueue::arrived(double t) {
  if (frames_.empty() || frames_.front().first > t + 1e-9) return std::nullopt;
  std::pair<double, world::DepthImage> f = std::move(frames_.front());
  frames_.pop_front();
  return f;
}

SensorsConfig read_sensors(const Config& config) {
  SensorsConfig s;
  const std::string where = config.source() + ": sensors";
  std::string depth = "profile", odometry = "profile", latency = "profile";
  YAML::Node node = config.section("sensors"), vio, delays;
  SectionReader(node, where)
      .field("profile", s.profile)
      .field("depth", depth)
      .field("odometry", odometry)
      .field("latency", latency)
      .field("vio", vio)
      .field("latency_model", delays)
      .finish();
  OdometryConfig& v = s.vio;
  SectionReader(vio, where + ".vio")
      .field("rate_hz", v.rate_hz)
      .field("position_sigma_m", v.position_sigma_m)
      .field("velocity_sigma_mps", v.velocity_sigma_mps)
      .field("position_bias_walk_m", v.position_bias_walk_m)
      .field("velocity_bias_walk_mps", v.velocity_bias_walk_mps)
      .field("delay_s", v.delay_s)
      .field("feeds_controller", v.controller_on_estimate)
      .finish();
  v.validate("sensors.vio.");
  LatencyConfig& d = s.delays;
  SectionReader(delays, where + ".latency_model")
      .field("exposure_to_plan_s", d.exposure_to_plan_s)
      .field("exposure_sigma_s", d.exposure_sigma_s)
      .field("exposure_min_s", d.exposure_min_s)
      .field("transfer_s", d.transfer_s)
      .field("spike_probability", d.spike_probability)
      .field("spike_min_s", d.spike_min_s)
      .field("spike_max_s", d.spike_max_s)
      .field("drop_probability", d.drop_probability)
      .field("command_delay_s", d.command_delay_s)
      .finish();
  d.validate();

  // What each profile switches on: depth, odometry, latency.
  static constexpr std::array<std::array<bool, 3>, 5> kParts{{
      {false, false, false}, {true, false, false}, {false, true, false}, {false, false, true}, {true, true, true}}};
  int index = -1;
  for (int i = 0; kProfiles[i]; ++i)
    if (s.profile == kProfiles[i]) index = i;
  if (index < 0)
    throw error(where, ".profile must be ideal, d435, vio, latency or real, got '", s.profile, "'");
  const auto& on = kParts[static_cast<size_t>(index)];
  s.depth = part(depth, on[0], "sensors.depth");
  s.odometry = part(odometry, on[1], "sensors.odometry");
  s.latency = part(latency, on[2], "sensors.latency");
  d.enabled = s.latency;
  return s;
}

}  // namespace saga::sim
