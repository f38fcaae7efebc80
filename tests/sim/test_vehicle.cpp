// The simulated vehicle's odometry: a visual-inertial estimator's delay and drift against closed
// forms, over seeded flights of the ideal vehicle.
#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/sim/vehicle.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/error_message.hpp"
#include "test_planners.hpp"

namespace saga::sim {
namespace {

using testing::open_world;


// The reference: 2 m/s along x from the origin at 3 m.
TrackingCommand cruise(double t) {
  TrackingCommand c;
  c.position = Vec3(2.0 * t, 0, 3);
  c.velocity = Vec3(2.0, 0, 0);
  return c;
}

// Flies the ideal vehicle on the cruise for `seconds` at 50 Hz.
SimulatedVehicle fly(const OdometryConfig& o, std::uint64_t seed, double seconds) {
  const world::GeometricWorld w = open_world();
  SimulatedVehicle v(true, QuadrotorParams{}, ControllerGains{}, o, seed, Vec3(0, 0, 3), 0.0);
  for (int k = 0; k < static_cast<int>(std::lround(seconds * 50)); ++k) v.advance(cruise, k * 0.02, 0.02, 0.0, w, 0.1);
  return v;
}

TEST(VehicleOdometry, ADelayedSampleSaysWhereTheVehicleWasThatLongBefore) {
  for (const double delay : {0.0, 0.02, 0.05, 0.2}) {
    OdometryConfig o;
    o.delay_s = delay;
    const SimulatedVehicle v = fly(o, 1, 3.0);
    // At t = 3 s the last sample (100 Hz, so taken at most 10 ms ago) reports the state at t - delay.
    const double x = v.odometry().position.x();
    EXPECT_LE(x, 2.0 * (3.0 - delay) + 1e-9) << delay;
    EXPECT_GE(x, 2.0 * (3.0 - delay - 0.011)) << delay;
    EXPECT_EQ(v.odometry().velocity, Vec3(2, 0, 0));
    EXPECT_EQ(v.position().x(), 6.0);
  }
}

TEST(VehicleOdometry, TheBiasRandomWalksAtItsRate) {
  // Over T seconds the bias's sigma per axis is walk * sqrt(T); no white noise, no delay.
  OdometryConfig o;
  o.position_bias_walk_m = 0.1;
  o.velocity_bias_walk_mps = 0.05;
  const double T = 1.0;
  double sp = 0, sv = 0;
  const int n = 100;
  for (int seed = 0; seed < n; ++seed) {
    const SimulatedVehicle v = fly(o, static_cast<std::uint64_t>(seed), T);
    sp += (v.odometry().position - v.position()).squaredNorm();
    sv += (v.odometry().velocity - v.velocity()).squaredNorm();
  }
  // 300 axis draws: the sample sigma has a standard error of about 4%; the bound is three of them.
  EXPECT_NEAR(std::sqrt(sp / (3 * n)), 0.1 * std::sqrt(T), 0.12 * 0.1 * std::sqrt(T));
  EXPECT_NEAR(std::sqrt(sv / (3 * n)), 0.05 * std::sqrt(T), 0.12 * 0.05 * std::sqrt(T));
  // Without a walk the odometry is exact: the drift draws nothing.
  const SimulatedVehicle exact = fly(OdometryConfig{}, 3, T);
  EXPECT_EQ(exact.odometry().position, exact.position());
}

TEST(VehicleOdometry, BadSettingsAreNamed) {
  OdometryConfig o;
  o.delay_s = -0.1;
  EXPECT_EQ(saga::testing::error_message([&] { o.validate(); }), "sensors.vio.delay_s must be in [0, 1] s, got -0.1");
  o = {};
  o.position_bias_walk_m = std::nan("");
  EXPECT_NE(saga::testing::error_message([&] { fly(o, 1, 0.1); }).find("sensors.vio.position_bias_walk_m"),
            std::string::npos);
}

}  // namespace
}  // namespace saga::sim
