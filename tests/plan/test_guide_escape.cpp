// The guide's escape: a stall begins one escape that brakes, turns and follows the route, and the
// route is followed only where the map shows it clear.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <queue>
#include <thread>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/guide/guided_planner.hpp"
#include "saga/plan/search/guide_search.hpp"
#include "saga/plan/stack/flight_stack.hpp"
#include "support/error_message.hpp"
#include "support/occupancy_scenes.hpp"
#include "support/scenes.hpp"
#include "support/stub_planners.hpp"
#include "support/guided_harness.hpp"

#include "support/guide_paths.hpp"

namespace saga::plan {
namespace {

using namespace guide_test;
using saga::testing::near_route;
using saga::testing::path_clearance;
using saga::testing::segment;

using mapping::Occupancy;
using mapping::OccupancyConfig;
using mapping::OccupancyMap;

TEST(GuidedPlanner, AStallBeginsOneEscapeThatBrakesTurnsAndFollowsTheRoute) {
  testing::Scene open;
  const world::DepthImage depth = open.depth();
  GuideOptions o;
  o.escape_follow_m = 3.0;
  const Vec3 goal(30, 0, 1.5);
  // The vehicle stays where it is, moving (stuck against something unseen), frame after frame at
  // 30 Hz: no progress. `yaw`: where it faces (0: the goal, pi: away from it).
  struct Flown {
    int stalls = 0, brakes = 0, follows = 0;
    double stalled_at = -1;
    size_t avoided = 0;
    bool escaping = false;
  };
  const auto fly = [&](const GuideOptions& opts, double yaw, double speed, int frames) {
    Guided g = guided(opts);
    testing::Scene facing = open;
    facing.pose.yaw_rad = yaw;
    Flown f;
    for (int k = 0; k < frames; ++k) {
      PlanRequest r = request(depth, facing, goal, k / 30.0);
      r.velocity_body = Vec3(speed, 0, 0);
      const PlanResult res = g.planner->plan(r);
      EXPECT_EQ(res.status, PlanStatus::kOk);
      if (res.stall && f.stalls++ == 0) f.stalled_at = k / 30.0;
      if (res.best().source != PlanSource::kEscape) continue;
      const Trajectory& tr = res.best().trajectory;
      const Vec3 end_v = tr.velocity(tr.duration());
      if (end_v.norm() < 1e-6) {
        ++f.brakes;  // the brake to rest, towards the carrot behind (round the avoided place)
        EXPECT_GT(std::abs(res.look_yaw_rad), deg2rad(140));
      } else {
        ++f.follows;  // along the route (its first stretch runs to the goal, off the avoided place's side)
        const Vec3 along = r.R_wb * end_v;
        EXPECT_NEAR(along.head<2>().norm(), opts.escape_follow_speed_mps, 1e-6);
        EXPECT_GT(along.x(), 0.5 * opts.escape_follow_speed_mps);
        EXPECT_LE(testing::sampled_max(tr.quintic(), false), std::max(MotionLimits{}.max_speed_mps, speed) + 1e-6);
        const Vec3 end = r.R_wb * tr.position(tr.duration());
        EXPECT_NEAR(end.head<2>().norm(), 2.0, 0.3);  // the route's point 2 m on
      }
    }
    f.avoided = g.planner->avoided().size();
    f.escaping = g.planner->escaping();
    return f;
  };
  // Facing away, moving: one stall at stall_s, the brake and the turn for escape_max_s (the
  // request's speed never falls, nor does its heading turn); the route behind the camera is
  // unseen, so it is not followed: the base again.
  const Flown away = fly(o, kPi, 1.0, 30 * 9);
  EXPECT_EQ(away.stalls, 1);
  EXPECT_NEAR(away.stalled_at, o.stall_s, 0.25);
  EXPECT_NEAR(away.brakes, o.escape_max_s * 30, 2);
  EXPECT_EQ(away.follows, 0);
  EXPECT_EQ(away.avoided, 1u);
  EXPECT_FALSE(away.escaping);
  // Facing the carrot: no brake, the route (seen free) followed at once, for escape_follow_max_s
  // (the vehicle never gets on along it), then the base again.
  const Flown ahead = fly(o, 0.0, 1.0, 30 * 12);
  EXPECT_NEAR(ahead.follows, o.escape_follow_max_s * 30, 2);
  EXPECT_FALSE(ahead.escaping);
  EXPECT_EQ(ahead.stalls, 1);
  EXPECT_EQ(ahead.brakes, 0);
  EXPECT_GT(ahead.follows, 30);
  EXPECT_EQ(ahead.avoided, 1u);
  // No following: the brake alone, then the base.
  GuideOptions brake_only = o;
  brake_only.escape_follow_m = 0.0;
  const Flown brake = fly(brake_only, kPi, 1.0, 30 * 9);
  EXPECT_NEAR(brake.brakes, o.escape_max_s * 30, 2);
  EXPECT_EQ(brake.follows, 0);
  EXPECT_FALSE(brake.escaping);
  // escape off: no stall is ever reported.
  o.escape = false;
  const Flown off = fly(o, kPi, 1.0, 30 * 6);
  EXPECT_EQ(off.stalls, 0);
  EXPECT_EQ(off.brakes + off.follows, 0);
}

TEST(GuidedPlanner, TheRouteIsFollowedOnlyWhereTheMapShowsItClear) {
  // Stuck in front of a wall of touching pillars (x = 3.5, y from -2 to 2) with the goal beyond:
  // the route leads round an end of the wall, and every stretch the escape flies keeps
  // escape_clearance_m from what the map holds (brute force over its obstacle cells).
  testing::Scene wall;
  for (double y = -2; y <= 2.01; y += 0.4) wall.pillar(3.5, y, 0.25);
  const world::DepthImage depth = wall.depth();
  const Vec3 goal(30, 0, 1.5);
  for (const double clearance : {0.2, 0.4}) {
    GuideOptions o;
    o.escape_follow_m = 3.0;
    o.escape_clearance_m = clearance;
    o.escape_heading_deg = 180;  // no brake: the route followed at once
    Guided g = guided(o);
    int follows = 0;
    for (int k = 0; k < 30 * 8; ++k) {
      const PlanResult res = g.planner->plan(request(depth, wall, goal, k / 30.0));
      if (res.best().source != PlanSource::kEscape) continue;
      ++follows;
      const GuideGrid grid = project_map(g.planner->map(), 1.5, o.search);
      const Trajectory& tr = res.best().trajectory;
      std::vector<Vec2> samples;
      for (double t = 0; t <= tr.duration(); t += 0.01) samples.push_back((wall.pose.position + tr.position(t)).head<2>());
      // Up to a cell's diagonal: the escape tests the cells its samples fall in.
      EXPECT_GE(path_clearance(grid, samples), clearance - 0.15) << k;
    }
    EXPECT_GT(follows, 30) << clearance;
  }
  // A wall across the way at x = 3 with a gap 0.8 m wide on the route's line (its edges 0.4 m
  // either side), seen whole from x = -1, then the vehicle stuck at x = 1.5: the route runs
  // through the gap. With escape_clearance_m 0.4 no stretch through it is clear and none is flown;
  // with 0.2 they are, each keeping 0.2 m (up to a cell's half-diagonal).
  testing::Scene far_off, near;
  for (testing::Scene* sc : {&far_off, &near})
    for (double y = 0.6; y < 4.5; y += 0.4) {
      sc->pillar(3.0, y, 0.2);
      sc->pillar(3.0, -y, 0.2);
    }
  far_off.pose.position.x() = -1.0;
  near.pose.position.x() = 1.5;
  const world::DepthImage far_depth = far_off.depth(), near_depth = near.depth();
  for (const double clearance : {0.4, 0.2}) {
    GuideOptions o;
    o.search.clearance_cost = 1.0;  // a gap this narrow worth taking over the way round the wall
    o.escape_follow_m = 3.0;
    o.escape_clearance_m = clearance;
    o.escape_heading_deg = 180;
    Guided g = guided(o);
    for (int k = 0; k < 10; ++k) g.planner->plan(request(far_depth, far_off, goal, k / 30.0));
    int flown = 0;
    double least = std::numeric_limits<double>::infinity();
    for (int k = 10; k < 30 * 8; ++k) {
      const PlanResult res = g.planner->plan(request(near_depth, near, goal, k / 30.0));
      if (res.best().source != PlanSource::kEscape) continue;
      ++flown;
      const GuideGrid grid = project_map(g.planner->map(), 1.5, o.search);
      const Trajectory& tr = res.best().trajectory;
      std::vector<Vec2> samples;
      for (double t = 0; t <= tr.duration(); t += 0.01) samples.push_back((near.pose.position + tr.position(t)).head<2>());
      least = std::min(least, path_clearance(grid, samples));
    }
    ASSERT_FALSE(g.planner->route().empty());
    for (const Vec2& q : g.planner->route())
      if (q.x() < 3) EXPECT_LT(std::abs(q.y()), 0.3);  // through the gap, not round the wall
    if (clearance > 0.3) {
      EXPECT_EQ(flown, 0) << least;
    } else {
      EXPECT_GT(flown, 30);
      EXPECT_GE(least, clearance - 0.15);
      EXPECT_LT(least, 0.4);  // nearer than the other bar: that one refused these stretches
    }
  }
  EXPECT_TRUE(refused([](GuideOptions& o) { o.escape_clearance_m = 5.0; }, "guide.escape_clearance_m"));
  EXPECT_TRUE(refused([](GuideOptions& o) { o.escape_follow_speed_mps = 0.0; }, "guide.escape_follow_speed_mps"));
}

}  // namespace
}  // namespace saga::plan
