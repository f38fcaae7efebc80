// The sensors section (saga/sim/sensors.hpp): its profiles and parts, the latency model's draws
// against closed forms, and what each part does to a flight: frames late or dropped, the
// controller flying on a drifting estimate, a push that reanchoring notices.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>
#include <string>

#include "saga/core/config.hpp"
#include "saga/sim/episode.hpp"
#include "saga/sim/sensors.hpp"
#include "support/error_message.hpp"
#include "test_planners.hpp"

namespace saga::sim {
namespace {

using testing::open_map;
using testing::open_world;

Config with(std::initializer_list<const char*> sets) {
  Config c;
  for (const char* s : sets) c.set(s);
  return c;
}

TEST(Sensors, EachProfileSwitchesItsPartsAndEachPartCanBeSwitchedAlone) {
  struct Row {
    const char* profile;
    bool depth, odometry, latency;
  };
  for (const Row& r : {Row{"ideal", false, false, false}, Row{"d435", true, false, false}, Row{"vio", false, true, false},
                       Row{"latency", false, false, true}, Row{"real", true, true, true}}) {
    const SensorsConfig s = read_sensors(with({(std::string("sensors.profile=") + r.profile).c_str()}));
    EXPECT_EQ(s.depth, r.depth) << r.profile;
    EXPECT_EQ(s.odometry, r.odometry) << r.profile;
    EXPECT_EQ(s.latency, r.latency) << r.profile;
    EXPECT_EQ(s.delays.enabled, r.latency) << r.profile;
    EXPECT_TRUE(s.vio.controller_on_estimate);
  }
  // The default is the paper's: nothing sensed.
  const SensorsConfig none = read_sensors(Config{});
  EXPECT_EQ(none.profile, "ideal");
  EXPECT_FALSE(none.depth || none.odometry || none.latency);
  // A part's own key wins over the profile, either way.
  const SensorsConfig a = read_sensors(with({"sensors.profile=real", "sensors.depth=off"}));
  EXPECT_FALSE(a.depth);
  EXPECT_TRUE(a.odometry && a.latency);
  const SensorsConfig b = read_sensors(with({"sensors.latency=on"}));
  EXPECT_TRUE(b.latency);
  EXPECT_FALSE(b.depth || b.odometry);
}

TEST(Sensors, TheEpisodeTakesTheParts) {
  const EpisodeConfig ideal = read_episode_config(Config{});
  EXPECT_FALSE(ideal.stereo_depth || ideal.latency.enabled || ideal.odometry.controller_on_estimate);
  EXPECT_EQ(ideal.odometry.position_bias_walk_m, 0.0);
  const EpisodeConfig real = read_episode_config(with({"sensors.profile=real", "sensors.vio.delay_s=0.02"}));
  EXPECT_TRUE(real.stereo_depth);
  EXPECT_TRUE(real.latency.enabled);
  EXPECT_TRUE(real.odometry.controller_on_estimate);
  EXPECT_EQ(real.odometry.delay_s, 0.02);
  EXPECT_GT(real.odometry.position_bias_walk_m, 0.0);
  // One section for the odometry: sensors.vio, taken where the part is on (feeds_controller
  // included); off, the odometry is exact at its rate. An episode.odometry_* key is refused with
  // where it went.
  const EpisodeConfig on = read_episode_config(
      with({"sensors.odometry=on", "sensors.vio.delay_s=0.05", "sensors.vio.feeds_controller=false"}));
  EXPECT_EQ(on.odometry.delay_s, 0.05);
  EXPECT_FALSE(on.odometry.controller_on_estimate);
  const EpisodeConfig off = read_episode_config(with({"sensors.vio.delay_s=0.05", "sensors.vio.rate_hz=50"}));
  EXPECT_EQ(off.odometry.delay_s, 0.0);
  EXPECT_EQ(off.odometry.position_sigma_m, 0.0);
  EXPECT_EQ(off.odometry.rate_hz, 50.0);
  EXPECT_FALSE(off.odometry.controller_on_estimate);
  const std::string moved =
      saga::testing::error_message([&] { read_episode_config(with({"episode.odometry_delay_s=0.05"})); });
  EXPECT_NE(moved.find("episode.odometry_delay_s is now sensors.vio.delay_s"), std::string::npos) << moved;
  EXPECT_NE(saga::testing::error_message([&] { read_episode_config(with({"episode.odometry_feeds_controller=true"})); })
                .find("sensors.vio.feeds_controller"),
            std::string::npos);
}

TEST(Sensors, TheDefaultFileHoldsTheBuiltInValues) {
  const SensorsConfig file = read_sensors(Config::load(std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml"));
  const SensorsConfig built = read_sensors(Config{});
  EXPECT_EQ(file.profile, built.profile);
  EXPECT_EQ(file.vio.rate_hz, built.vio.rate_hz);
  EXPECT_EQ(file.vio.position_sigma_m, built.vio.position_sigma_m);
  EXPECT_EQ(file.vio.velocity_sigma_mps, built.vio.velocity_sigma_mps);
  EXPECT_EQ(file.vio.position_bias_walk_m, built.vio.position_bias_walk_m);
  EXPECT_EQ(file.vio.velocity_bias_walk_mps, built.vio.velocity_bias_walk_mps);
  EXPECT_EQ(file.vio.delay_s, built.vio.delay_s);
  EXPECT_EQ(file.delays.exposure_to_plan_s, built.delays.exposure_to_plan_s);
  EXPECT_EQ(file.delays.exposure_sigma_s, built.delays.exposure_sigma_s);
  EXPECT_EQ(file.delays.exposure_min_s, built.delays.exposure_min_s);
  EXPECT_EQ(file.delays.transfer_s, built.delays.transfer_s);
  EXPECT_EQ(file.delays.spike_probability, built.delays.spike_probability);
  EXPECT_EQ(file.delays.spike_min_s, built.delays.spike_min_s);
  EXPECT_EQ(file.delays.spike_max_s, built.delays.spike_max_s);
  EXPECT_EQ(file.delays.drop_probability, built.delays.drop_probability);
  EXPECT_EQ(file.delays.command_delay_s, built.delays.command_delay_s);
}

TEST(Sensors, BadSettingsAreNamed) {
  using saga::testing::error_message;
  EXPECT_NE(error_message([] { read_sensors(with({"sensors.profile=stereo"})); })
                .find("sensors.profile must be ideal, d435, vio, latency or real, got 'stereo'"),
            std::string::npos);
  EXPECT_EQ(error_message([] { read_sensors(with({"sensors.depth=yes"})); }),
            "sensors.depth must be profile, on or off, got 'yes'");
  EXPECT_NE(error_message([] { read_sensors(with({"sensors.vio.drift=1"})); }).find("unknown key 'drift'"),
            std::string::npos);
  EXPECT_EQ(error_message([] { read_sensors(with({"sensors.latency_model.drop_probability=1.5"})); }),
            "sensors.latency_model.drop_probability must be in [0, 0.9], got 1.5");
  EXPECT_EQ(error_message([] { read_sensors(with({"sensors.latency_model.spike_max_s=0.01"})); }),
            "sensors.latency_model.spike_max_s must be in [0.02, 1] s (and >= spike_min_s), got 0.01");
  EXPECT_EQ(error_message([] { read_sensors(with({"sensors.vio.delay_s=-1"})); }),
            "sensors.vio.delay_s must be in [0, 1] s, got -1");
  EXPECT_NE(error_message([] { read_episode_config(with({"episode.gust_velocity_mps=[1, 2]"})); })
                .find("episode.gust_velocity_mps must have 3 values"),
            std::string::npos);
  EXPECT_NE(error_message([] { read_episode_config(with({"episode.gust_at_s=2", "episode.ideal_tracking=true"})); })
                .find("cannot be pushed"),
            std::string::npos);
}

TEST(LatencyModel, DelaysAndDropsDrawnAsTheirClosedForms) {
  LatencyConfig l;
  Rng rng(1);
  EXPECT_EQ(l.frame_delay(rng), 0.0);  // off: no delay, nothing drawn
  Rng fresh(1);
  EXPECT_EQ(rng.uniform(), fresh.uniform());
  l.enabled = true;
  // No jitter, no spikes: exactly max(min, mean) + transfer.
  l.exposure_sigma_s = 0.0;
  l.spike_probability = 0.0;
  l.drop_probability = 0.0;
  EXPECT_DOUBLE_EQ(*l.frame_delay(rng), 0.018 + 0.004);
  l.exposure_to_plan_s = 0.005;  // below its floor
  EXPECT_DOUBLE_EQ(*l.frame_delay(rng), 0.010 + 0.004);
  // Every frame spiked, a third dropped: the spike's mean is (min + max) / 2, the drop rate 1/3.
  l.exposure_to_plan_s = 0.018;
  l.spike_probability = 1.0;
  l.drop_probability = 1.0 / 3;
  const int n = 30000;
  int dropped = 0;
  double sum = 0, lo = 1, hi = 0;
  for (int i = 0; i < n; ++i) {
    const std::optional<double> d = l.frame_delay(rng);
    if (!d) {
      ++dropped;
      continue;
    }
    sum += *d;
    lo = std::min(lo, *d);
    hi = std::max(hi, *d);
  }
  const double p = static_cast<double>(dropped) / n;
  EXPECT_NEAR(p, 1.0 / 3, 4 * std::sqrt(p * (1 - p) / n));
  // U(20, 60) ms has sigma 11.5 ms; over 20,000 kept frames the mean's standard error is 0.08 ms.
  EXPECT_NEAR(sum / (n - dropped), 0.022 + 0.040, 4 * 0.0116 / std::sqrt(n - dropped));
  EXPECT_GE(lo, 0.022 + 0.020 - 1e-12);
  EXPECT_LE(hi, 0.022 + 0.060 + 1e-12);
}


TEST(VehicleOnEstimate, TheControllerHoldsTheEstimateOnTheReferenceAndTheTruthDriftsByTheBias) {
  // Hovering 20 s at (0, 0, 3) with a drifting position estimate: flying on the truth, the vehicle
  // stays and the odometry drifts; flying on the estimate, the estimate stays and the vehicle drifts
  // by the bias (the same seed: the same bias).
  OdometryConfig o;
  o.position_bias_walk_m = 0.05;
  const world::GeometricWorld w = open_world();
  const auto hover = [](double) {
    TrackingCommand c;
    c.position = Vec3(0, 0, 3);
    return c;
  };
  const auto fly = [&](bool on_estimate) {
    OdometryConfig oc = o;
    oc.controller_on_estimate = on_estimate;
    SimulatedVehicle v(false, QuadrotorParams{}, ControllerGains{}, oc, 7, Vec3(0, 0, 3), 0.0);
    for (int k = 0; k < 1000; ++k) v.advance(hover, k * 0.02, 0.02, 0.0, w, 0.1);
    return v;
  };
  const SimulatedVehicle truth = fly(false), estimate = fly(true);
  const Vec3 bias = truth.odometry().position - truth.position();
  ASSERT_GT(bias.norm(), 0.05);  // 0.05 x sqrt(20) = 0.22 m a axis expected
  EXPECT_LT((truth.position() - Vec3(0, 0, 3)).norm(), 0.01);
  // The estimate lags its walking bias a little (a walk moves faster than the controller's
  // bandwidth at instants: 9 cm here against the bias's 45 cm); the truth follows minus the bias.
  EXPECT_LT((estimate.odometry().position - Vec3(0, 0, 3)).norm(), 0.3 * bias.norm());
  EXPECT_LT((estimate.position() - (Vec3(0, 0, 3) - bias)).norm(), 0.3 * bias.norm());
}

TEST(VehicleOnEstimate, APushChangesTheVelocityAtOnce) {
  const world::GeometricWorld w = open_world();
  SimulatedVehicle v(false, QuadrotorParams{}, ControllerGains{}, OdometryConfig{}, 1, Vec3(0, 0, 3), 0.0);
  v.push(Vec3(0, 2, 0));
  EXPECT_EQ(v.velocity(), Vec3(0, 2, 0));
  SimulatedVehicle ideal(true, QuadrotorParams{}, ControllerGains{}, OdometryConfig{}, 1, Vec3(0, 0, 3), 0.0);
  EXPECT_NE(saga::testing::error_message([&] { ideal.push(Vec3(0, 2, 0)); }).find("cannot be pushed"), std::string::npos);
  EXPECT_NE(saga::testing::error_message([&] { v.push(Vec3(0, std::nan(""), 0)); }).find("must be finite"),
            std::string::npos);
}


TEST(EpisodeSensing, LateFramesAreFewerAndLaterAndTheFlightStillArrives) {
  const world::GeometricWorld w(open_map());
  EpisodeConfig c;
  c.max_speed_mps = 3.0;
  testing::GoalPlanner p(3.0);
  const EpisodeResult on_time = run_episode(w, p, c);
  c.latency.enabled = true;
  c.latency.drop_probability = 0.2;
  c.noise_seed = 5;
  const EpisodeResult late = run_episode(w, p, c), again = run_episode(w, p, c);
  ASSERT_EQ(on_time.outcome, EpisodeOutcome::kSuccess);
  ASSERT_EQ(late.outcome, EpisodeOutcome::kSuccess);
  EXPECT_EQ(late.trace.size(), again.trace.size());  // seeded
  EXPECT_EQ(late.dropped_frames, again.dropped_frames);
  EXPECT_EQ(on_time.dropped_frames, 0);
  // About a fifth of the frames dropped (the flight's ~750 frames: 3 standard errors is 0.044).
  const int frames = late.plans + late.dropped_frames;
  EXPECT_NEAR(static_cast<double>(late.dropped_frames) / frames, 0.2, 0.05);
  // A plan is made when its frame arrives, ~22 ms after the exposure: never on the exposure's tick
  // (the 50 Hz ticks are 20 ms apart, the 30 Hz frames land on them), mostly on the next one.
  int planned_ticks = 0;
  for (const TracePoint& tp : late.trace) planned_ticks += tp.planned;
  EXPECT_GT(planned_ticks, 0);
  EXPECT_LE(planned_ticks, late.plans);
  // Every frame spiked by up to 60 ms: the frames still reach the planner in order (a plan never
  // starts before the one it replaces), and the flight arrives.
  c.latency.drop_probability = 0.0;
  c.latency.spike_probability = 1.0;
  std::vector<double> starts;
  const EpisodeResult spiked = run_episode(w, p, c, world::CameraConfig{}, QuadrotorParams{}, ControllerGains{},
                                           [&](const PlanEvent& e) { starts.push_back(e.time_s); });
  EXPECT_EQ(spiked.outcome, EpisodeOutcome::kSuccess);
  ASSERT_GT(starts.size(), 100u);
  for (size_t i = 1; i < starts.size(); ++i) ASSERT_GE(starts[i], starts[i - 1]) << i;
}

TEST(EpisodeSensing, APushMovesTheVehicleOffItsReferenceAndReanchoringPlansFromIt) {
  const world::GeometricWorld w(open_map());
  EpisodeConfig c;
  c.max_speed_mps = 3.0;
  c.gust_at_s = 6.0;
  c.gust_velocity_mps = Vec3(0, 4, 0);  // a knock sideways
  testing::GoalPlanner p(3.0);
  c.start.from = plan::PlanFrom::kReference;
  const EpisodeResult reference = run_episode(w, p, c);
  c.start.from = plan::PlanFrom::kReanchor;
  const EpisodeResult reanchor = run_episode(w, p, c);
  EXPECT_EQ(reference.outcome, EpisodeOutcome::kSuccess);
  EXPECT_EQ(reanchor.outcome, EpisodeOutcome::kSuccess);
  EXPECT_EQ(reference.measured_starts, 0);
  // 4 m/s off the reference's velocity is past the 1 m/s bound: a few plans start from the
  // measurement, then the vehicle is back within the bound of its new reference.
  EXPECT_GE(reanchor.measured_starts, 1);
  EXPECT_LE(reanchor.measured_starts, 10);
  // The push shows in the truth: the vehicle leaves the x axis by decimetres.
  double off = 0;
  for (const TracePoint& tp : reanchor.trace) off = std::max(off, std::abs(tp.position.y()));
  EXPECT_GT(off, 0.2);
  // Without a push no plan starts from the measurement.
  c.gust_at_s = -1;
  EXPECT_EQ(run_episode(w, p, c).measured_starts, 0);
}

}  // namespace
}  // namespace saga::sim
