#include <gtest/gtest.h>

#include "saga/core/frames.hpp"
#include "saga/core/error.hpp"
#include "saga/core/quintic.hpp"
#include "saga/plan/planner.hpp"
#include "saga/sim/metrics.hpp"
#include "saga/sim/quadrotor.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::sim {
namespace {

TEST(Quadrotor, FreeFallAndHoverAreExact) {
  const QuadrotorParams p;
  Quadrotor q(p, QuadrotorState{});
  q.step(Wrench{}, 1.0);
  // Falling with quadratic drag: v(t) = -v_term tanh(t g / v_term), v_term = sqrt(m g / k).
  const double v_term = std::sqrt(p.mass_kg * kGravity / p.drag_coefficient);
  EXPECT_NEAR(q.state().velocity.z(), -v_term * std::tanh(kGravity / v_term), 1e-5);
  QuadrotorParams nodrag = p;
  nodrag.drag_coefficient = 0.0;
  Quadrotor f(nodrag, QuadrotorState{});
  f.step(Wrench{}, 1.0);
  EXPECT_NEAR(f.state().position.z(), -0.5 * kGravity, 1e-6);  // the thrust decays from zero: none
  Quadrotor h(p, Quadrotor::hovering_at(Vec3(1, 2, 3), 0.4, p));
  h.step(Wrench{p.mass_kg * kGravity, Vec3::Zero()}, 2.0);
  EXPECT_LT((h.state().position - Vec3(1, 2, 3)).norm(), 1e-9);
}

TEST(Quadrotor, MotorLagIsFirstOrder) {
  QuadrotorParams p;
  p.drag_coefficient = 0;
  Quadrotor q(p, Quadrotor::hovering_at(Vec3::Zero(), 0, p));
  const double hover = p.mass_kg * kGravity;
  q.step(Wrench{hover + 1.0, Vec3::Zero()}, p.motor_time_constant_s);
  EXPECT_NEAR(q.state().actual.thrust_n - hover, 1.0 - std::exp(-1.0), 1e-4);
}

TEST(So3Controller, HoverHoldsPositionFromAnOffset) {
  const QuadrotorParams p;
  const So3Controller ctl(p);
  QuadrotorState s0 = Quadrotor::hovering_at(Vec3(0.5, -0.3, 1.2), 0.0, p);
  Quadrotor q(p, s0);
  TrackingCommand c;
  c.position = Vec3(0, 0, 1.5);
  c.yaw_rad = 0.7;
  for (int k = 0; k < 15000; ++k) q.step(ctl.compute(q.state(), c), 1e-3);  // 15 s
  EXPECT_LT((q.state().position - c.position).norm(), 1e-3);
  EXPECT_LT(q.state().velocity.norm(), 1e-3);
  const Vec3 x = q.state().R_wb.col(0);
  EXPECT_NEAR(std::atan2(x.y(), x.x()), 0.7, 1e-3);
}

// Tracking a quintic at benchmark speeds: the position error stays within 0.2 m.
TEST(So3Controller, TracksAQuinticWithinABound) {
  const QuadrotorParams p;
  const So3Controller ctl(p);
  State a, b;
  a.position = Vec3(0, 0, 1.5);
  b.position = Vec3(12, 4, 2.0);
  b.velocity = Vec3(4, 0, 0);
  const Quintic traj(a, b, 4.0);
  Quadrotor q(p, Quadrotor::hovering_at(a.position, 0, p));
  double worst = 0;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * 1e-3;
    TrackingCommand c{traj.position(t), traj.velocity(t), traj.acceleration(t), 0.0};
    q.step(ctl.compute(q.state(), c), 1e-3);
    worst = std::max(worst, (q.state().position - traj.position(t + 1e-3)).norm());
  }
  std::printf("quintic tracking: worst position error %.3f m (max speed %.2f m/s)\n", worst, traj.max_speed());
  EXPECT_LT(worst, 0.2);
}

TEST(Metrics, StraightLineAtConstantSpeed) {
  world::MapSpec m;
  m.bounds = {Vec3(-5, -5, 0), Vec3(30, 5, 5)};
  m.ground = false;
  m.obstacles.emplace_back(world::Box{Vec3(10, 3.5, 2), Vec3(20, 0.5, 2), 0.0});  // wall face at y = 3
  const world::GeometricWorld w(m);
  std::vector<TracePoint> trace;
  for (int k = 0; k <= 250; ++k) {  // 5 s at 50 Hz, 3 m/s along x at y = 1
    TracePoint p;
    p.t = k * 0.02;
    p.position = Vec3(3.0 * p.t, 1.0, 2.0);
    p.velocity = Vec3(3, 0, 0);
    p.command_position = p.position;
    p.command_velocity = p.velocity;
    if (k % 10 == 0) {
      p.planned = true;
      p.chosen_anchor = 7;
      p.planning_latency_ms = 1.0 + (k % 20 == 0);
    }
    trace.push_back(p);
  }
  const FlightMetrics f = compute_metrics(trace, w);
  EXPECT_NEAR(f.time_s, 5.0, 1e-12);
  EXPECT_NEAR(f.length_m, 15.0, 1e-9);
  EXPECT_NEAR(f.smoothness, 0.0, 1e-20);
  EXPECT_NEAR(f.avg_clearance_m, 2.0, 1e-12);
  EXPECT_NEAR(f.min_clearance_m, 2.0, 1e-12);
  EXPECT_NEAR(f.max_speed_mps, 3.0, 1e-12);
  EXPECT_NEAR(f.mean_latency_ms, 1.5, 1e-12);  // 13 plans of 2 ms, 13 of 1 ms
  EXPECT_EQ(f.anchor_switch_rate, 0.0);          // always anchor 7
  // Plans at k = 0, 10, ..., 250 (26): switch to anchor 8 at k = 50 and back at k = 60 -> 2 of 25.
  trace[50].chosen_anchor = 8;
  EXPECT_NEAR(compute_metrics(trace, w).anchor_switch_rate, 2.0 / 25.0, 1e-15);
  trace[50].chosen_anchor = 7;
  // The shared arrival stop from k = 210 on (5 plans: 220 and 240 of 2 ms, three of 1 ms) is a
  // decision (one switch into it) but not the planner's latency: 11 of 2 ms and 10 of 1 ms remain.
  for (int k = 210; k <= 250; k += 10) {
    trace[static_cast<size_t>(k)].source = plan::PlanSource::kArrival;
    trace[static_cast<size_t>(k)].chosen_anchor = -1;
  }
  EXPECT_NEAR(compute_metrics(trace, w).mean_latency_ms, (11 * 2.0 + 10 * 1.0) / 21.0, 1e-12);
  EXPECT_NEAR(compute_metrics(trace, w).anchor_switch_rate, 1.0 / 25.0, 1e-15);
  for (int k = 210; k <= 250; k += 10) {
    trace[static_cast<size_t>(k)].source = plan::PlanSource::kLattice;
    trace[static_cast<size_t>(k)].chosen_anchor = 7;
  }
  // A commanded acceleration step of 1 m/s^2 over one 0.02 s interval: (1 / 0.02)^2 * 0.02 = 50.
  trace[100].command_acceleration = Vec3(1, 0, 0);
  for (size_t k = 101; k < trace.size(); ++k) trace[k].command_acceleration = Vec3(1, 0, 0);
  EXPECT_NEAR(compute_metrics(trace, w).smoothness, 50.0, 1e-9);
  EXPECT_THROW(compute_metrics({trace[0]}, w), Error);
  // Avg./Min. Safety leave the ground out: at 0.5 m above it, 2 m from the wall, the safety is 2 m.
  world::MapSpec grounded = m;
  grounded.ground = true;
  const world::GeometricWorld wg(grounded);
  for (auto& p : trace) p.position.z() = 0.5;
  const FlightMetrics low = compute_metrics(trace, wg);
  EXPECT_NEAR(low.avg_clearance_m, 2.0, 1e-12);
  EXPECT_NEAR(low.min_clearance_m, 2.0, 1e-12);
  EXPECT_NEAR(wg.distance(trace[0].position), 0.5, 1e-12);  // collisions still count the ground
}

}  // namespace
}  // namespace saga::sim
