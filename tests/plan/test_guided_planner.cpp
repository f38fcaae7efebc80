// The guided planner (NAME+guide): the base steered round a wall it has seen, the frame fused
// beside the base, the carrot in sight, the flight region's fence, the default file's options,
// the names and the flight stack.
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
#include "saga/plan/stack/planner_registry.hpp"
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

TEST(GuidedPlanner, SteersTheBaseAroundAWallItHasSeen) {
  // A wall of touching pillars 3.5 m ahead from y = -2 to 2 (within the map's rays), the goal
  // 30 m beyond it.
  testing::Scene wall;
  for (double y = -2; y <= 2.01; y += 0.4) wall.pillar(3.5, y, 0.25);
  const Vec3 goal(30, 0, 1.5);
  Guided g = guided();
  const world::DepthImage depth = wall.depth();
  // A cell is occupied after six hits (from map.p_min by map.p_hit to map.p_occupied): ten
  // frames, 0.1 s apart, the route searched every second one.
  PlanResult res;
  for (int k = 0; k < 10; ++k) res = g.planner->plan(request(depth, wall, goal, 0.1 * k));
  ASSERT_EQ(g.recorder->goals.size(), 10u);
  const Vec3 first = g.recorder->goals[0], asked = g.recorder->goals[9];
  EXPECT_LT(std::abs(std::atan2(first.y(), first.x())), deg2rad(4));  // one frame is not yet an obstacle
  EXPECT_NEAR(asked.norm(), 10.0, 1e-6);  // the carrot's direction (lookahead_m along the route) at goal_distance_m
  EXPECT_GT(std::abs(std::atan2(asked.y(), asked.x())), deg2rad(20));  // towards one end of the wall
  EXPECT_TRUE(res.steer_goal_body.isApprox(asked));
  EXPECT_FALSE(res.stall);
  EXPECT_GT(res.latency_ms, 0.0);
  EXPECT_FALSE(g.planner->route().empty());
  // Fusing every second frame, the same ten frames are five hits: the wall is not yet occupied.
  GuideOptions sparse;
  sparse.fuse_every_frames = 2;
  Guided s = guided(sparse);
  for (int k = 0; k < 10; ++k) s.planner->plan(request(depth, wall, goal, 0.1 * k));
  EXPECT_LT(std::abs(std::atan2(s.recorder->goals.back().y(), s.recorder->goals.back().x())), deg2rad(4));
  for (int k = 10; k < 14; ++k) s.planner->plan(request(depth, wall, goal, 0.1 * k));
  EXPECT_GT(std::abs(std::atan2(s.recorder->goals.back().y(), s.recorder->goals.back().x())), deg2rad(20));
  // With nothing ahead the carrot lies on the straight line.
  testing::Scene open;
  Guided h = guided();
  const world::DepthImage clear = open.depth();
  h.planner->plan(request(clear, open, goal, 0.0));
  EXPECT_LT(std::abs(std::atan2(h.recorder->goals[0].y(), h.recorder->goals[0].x())), deg2rad(4));
  // reset forgets the map: the wall is gone until seen again.
  g.planner->reset();
  EXPECT_TRUE(g.planner->route().empty());
  for (int k = 0; k < 5; ++k) g.planner->plan(request(clear, open, goal, 0.1 * k));
  EXPECT_LT(std::abs(std::atan2(g.recorder->goals.back().y(), g.recorder->goals.back().x())), deg2rad(4));
}

// A base that throws on its `fail_at`-th plan (0-based), else plans as GoalRecorder.
class ThrowingBase final : public Planner {
 public:
  explicit ThrowingBase(int fail_at) : fail_at_(fail_at) {}
  PlanResult plan(const PlanRequest& r) override {
    if (calls_++ == fail_at_) throw Error("the base failed");
    return recorder_.plan(r);
  }
  std::string name() const override { return "thrower"; }

 private:
  int fail_at_, calls_ = 0;
  GoalRecorder recorder_;
};

TEST(GuidedPlanner, FusingBesideTheBaseLeavesTheMapOfFusingFirstAfterEveryFrame) {
  // The wall of SteersTheBaseAroundAWallItHasSeen, fused before the base plans and beside it: after
  // every plan() the two maps hold the same log-odds in every cell around the wall (brute force),
  // and the beside planner steers round it too, a search later at most.
  // The vehicle creeps towards the wall (each frame rendered where it is, the map's box moved), and
  // a base that takes 2 ms so that the fusion really runs beside it; every frame, and every second.
  testing::Scene wall;
  for (double y = -2; y <= 2.01; y += 0.4) wall.pillar(3.5, y, 0.25);
  const Vec3 goal(30, 0, 1.5);
  for (const int every : {1, 2}) {
    GuideOptions inline_options, beside;
    inline_options.fuse_every_frames = beside.fuse_every_frames = every;
    inline_options.fuse_beside = false;
    beside.fuse_beside = true;
    Guided first = guided(inline_options), b = guided(beside);
    b.recorder->delay_ms = 2.0;
    for (int k = 0; k < 16; ++k) {
      testing::Scene at = wall;
      at.pose.position.x() += 0.04 * k;
      const world::DepthImage frame = at.depth();
      const PlanRequest r = request(frame, at, goal, 0.1 * k);
      first.planner->plan(r);
      const PlanResult res = b.planner->plan(r);
      EXPECT_GE(res.parts.map_ms, 0.0);
      int differing = 0, known = 0;
      for (double x = 0.05; x < 5.0; x += 0.1)
        for (double y = -2.95; y < 3.0; y += 0.1)
          for (double z = 0.05; z < 3.0; z += 0.1) {
            const Vec3 p(x, y, z);
            const float l = first.planner->map().log_odds(first.planner->map().cell_of(p));
            differing += l != b.planner->map().log_odds(b.planner->map().cell_of(p));
            known += l != mapping::OccupancyMap::kUnknownLogOdds;
          }
      ASSERT_EQ(differing, 0) << "frame " << k << ", fusing every " << every;
      ASSERT_GT(known, 1000) << "frame " << k;
    }
    const Vec3 asked = b.recorder->goals.back();
    EXPECT_GT(std::abs(std::atan2(asked.y(), asked.x())), deg2rad(20)) << "fusing every " << every;
    // The first frame's route was searched on an empty map: straight on.
    EXPECT_LT(std::abs(std::atan2(b.recorder->goals[0].y(), b.recorder->goals[0].x())), deg2rad(4));
  }
  const world::DepthImage depth = wall.depth();
  GuideOptions beside;
  beside.fuse_beside = true;
  // A base that throws: the error reaches the caller after the frame's fusion has ended, and the
  // next frame plans (no job left behind, no deadlock).
  GuidedPlanner g(std::make_unique<ThrowingBase>(1), beside, OccupancyConfig{}, world::CameraConfig{}, MotionLimits{});
  g.plan(request(depth, wall, goal, 0.0));
  EXPECT_NE(saga::testing::error_message([&] { g.plan(request(depth, wall, goal, 0.1)); }).find("the base failed"),
            std::string::npos);
  for (int k = 2; k < 5; ++k) EXPECT_EQ(g.plan(request(depth, wall, goal, 0.1 * k)).status, PlanStatus::kOk);
}

TEST(GuidedPlanner, TheCarrotIsWhereTheStraightLineFromTheVehicleStaysClear) {
  // A pillar 1.6 m ahead, a little to the left: the route bends round its right side and comes
  // back towards the goal's line, so the point 4 m along it lies behind the pillar as seen from
  // the vehicle. Seeded variations of the pillar's place and size.
  Rng rng(44);
  const Vec3 goal(30, 0, 1.5);
  int pulled_in = 0;
  for (int trial = 0; trial < 12; ++trial) {
    testing::Scene scene;
    const double y = 0.1 + 0.3 * (trial % 4) / 3.0, r = 0.25 + 0.05 * (trial % 3);
    scene.pillar(1.6 + 0.1 * (trial % 2), y, r);
    const world::DepthImage depth = scene.depth();
    GuideOptions on, off;
    on.sight_clearance_m = 0.5;
    off.sight_clearance_m = 0.0;
    Guided with = guided(on), without = guided(off);
    for (int k = 0; k < 10; ++k) {
      with.planner->plan(request(depth, scene, goal, 0.1 * k));
      without.planner->plan(request(depth, scene, goal, 0.1 * k));
    }
    ASSERT_TRUE(with.planner->carrot_world() && without.planner->carrot_world());
    const Vec2 p = scene.pose.position.head<2>();
    const Vec2 near = with.planner->carrot_world()->head<2>(), far = without.planner->carrot_world()->head<2>();
    const GuideOptions& o = on;
    const GuideGrid g = project_map(with.planner->map(), 1.5, o.search);
    // The carrot lies on the route, no nearer than sight_min_m along it, and its line keeps the bar
    // (the vehicle starts clear of the pillar by more than sight_clearance_m), up to a cell's
    // half-diagonal: the guide tests the clearance of the cells the line's samples fall in.
    EXPECT_GE((near - p).norm(), o.sight_min_m - 0.25);
    EXPECT_LE((near - p).norm(), o.lookahead_m + 1e-6);
    EXPECT_TRUE(near_route(g, near, with.planner->route()));
    EXPECT_GE(path_clearance(g, segment(p, near)), o.sight_clearance_m - 0.15) << trial;
    if ((near - far).norm() > 0.05) {
      ++pulled_in;
      // Pulled in only because the far point's line runs nearer than the bar.
      EXPECT_LT(path_clearance(g, segment(p, far)), o.sight_clearance_m + 0.15) << trial;
      EXPECT_LT((near - p).norm(), (far - p).norm());
    }
    // The base is asked for the carrot's bearing.
    const Vec3 asked = with.recorder->goals.back();
    EXPECT_NEAR(std::atan2(asked.y(), asked.x()), std::atan2(near.y() - p.y(), near.x() - p.x()), 1e-6);
  }
  EXPECT_GE(pulled_in, 6);  // most of these pillars hide the far point
  EXPECT_TRUE(refused([](GuideOptions& o) { o.sight_clearance_m = 2.0; }, "guide.sight_clearance_m"));
  EXPECT_TRUE(refused([](GuideOptions& o) { o.sight_min_m = 5.0; }, "guide.sight_min_m"));
}

TEST(GuidedPlanner, TheFlightRegionFencesTheRouteUnlessAFenceIsGiven) {
  const world::Aabb region{Vec3(-45, -25, -5), Vec3(45, 25, 11)};
  GuideOptions o;
  o.fence_to_region(region);
  EXPECT_TRUE(o.search.fence.empty());  // off by default
  o.fence_inset_m = 1.0;
  o.fence_to_region(region);
  EXPECT_EQ(o.search.fence, (std::vector<double>{-44, -24, 44, 24}));
  GuideOptions given;
  given.fence_inset_m = 1.0;
  given.search.fence = {0, 0, 5, 5};
  given.fence_to_region(region);
  EXPECT_EQ(given.search.fence, (std::vector<double>{0, 0, 5, 5}));
  GuideOptions off;
  off.fence_inset_m = -1;
  off.fence_to_region(region);
  EXPECT_TRUE(off.search.fence.empty());
  GuideOptions wide;
  wide.fence_inset_m = 30;  // more than half the region's width
  EXPECT_NE(saga::testing::error_message([&] { wide.fence_to_region(region); }).find("guide.fence_inset_m"),
            std::string::npos);
  // Fenced, the route to a goal beyond the fence's edge ends inside it: the fence is an obstacle.
  OccupancyMap map = mapping::testing::centred_map(Vec3(12, 12, 5), 0.25);
  GuideSearchOptions fenced;
  fenced.fence = {-6, -6, 3, 6};
  const std::optional<GuideRoute> r = guide_search(project_map(map, 1.5, fenced), Vec2(0, 0), Vec2(4, 0), fenced);
  ASSERT_TRUE(r);
  for (const Vec2& p : r->points) EXPECT_LE(p.x(), 3.0 + 1e-9);
}

TEST(GuidedPlanner, TheDefaultFileHoldsTheBuiltInOptions) {
  // A command flies the built-in options unless given --config: configs/default.yaml must say them.
  const GuideOptions f = read_guide_options(Config::load(std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml")), b;
  const GuideSearchOptions &fs = f.search, &bs = b.search;
  EXPECT_EQ(fs.resolution_m, bs.resolution_m);
  EXPECT_EQ(fs.band_below_m, bs.band_below_m);
  EXPECT_EQ(fs.band_above_m, bs.band_above_m);
  EXPECT_EQ(fs.unknown_cost, bs.unknown_cost);
  EXPECT_EQ(fs.hard_clearance_m, bs.hard_clearance_m);
  EXPECT_EQ(fs.soft_clearance_m, bs.soft_clearance_m);
  EXPECT_EQ(fs.clearance_cost, bs.clearance_cost);
  EXPECT_EQ(fs.blocked_cost, bs.blocked_cost);
  EXPECT_EQ(fs.avoid_radius_m, bs.avoid_radius_m);
  EXPECT_EQ(fs.avoid_cost, bs.avoid_cost);
  EXPECT_EQ(fs.switch_cost, bs.switch_cost);
  EXPECT_EQ(fs.fence, bs.fence);
  EXPECT_EQ(fs.max_expansions, bs.max_expansions);
  EXPECT_EQ(f.pixel_stride, b.pixel_stride);
  EXPECT_EQ(f.map_height_m, b.map_height_m);
  EXPECT_EQ(f.fuse_every_frames, b.fuse_every_frames);
  EXPECT_EQ(f.fuse_beside, b.fuse_beside);
  EXPECT_EQ(f.lookahead_m, b.lookahead_m);
  EXPECT_EQ(f.sight_clearance_m, b.sight_clearance_m);
  EXPECT_EQ(f.sight_min_m, b.sight_min_m);
  EXPECT_EQ(f.goal_distance_m, b.goal_distance_m);
  EXPECT_EQ(f.search_interval_s, b.search_interval_s);
  EXPECT_EQ(f.search_every_frames, b.search_every_frames);
  EXPECT_EQ(f.steer_yaw, b.steer_yaw);
  EXPECT_EQ(f.escape, b.escape);
  EXPECT_EQ(f.stall_s, b.stall_s);
  EXPECT_EQ(f.stall_progress_m, b.stall_progress_m);
  EXPECT_EQ(f.reroute_m, b.reroute_m);
  EXPECT_EQ(f.escape_speed_mps, b.escape_speed_mps);
  EXPECT_EQ(f.escape_heading_deg, b.escape_heading_deg);
  EXPECT_EQ(f.escape_max_s, b.escape_max_s);
  EXPECT_EQ(f.escape_follow_m, b.escape_follow_m);
  EXPECT_EQ(f.escape_follow_speed_mps, b.escape_follow_speed_mps);
  EXPECT_EQ(f.escape_follow_max_s, b.escape_follow_max_s);
  EXPECT_EQ(f.escape_clearance_m, b.escape_clearance_m);
  EXPECT_EQ(f.fence_inset_m, b.fence_inset_m);
}

TEST(GuidedPlanner, NamesAndTheFlightStack) {
  const PlannerSpec a = PlannerSpec::parse("saga+guide+check");
  EXPECT_TRUE(a.guide);
  EXPECT_TRUE(a.check);
  EXPECT_EQ(a.base, "saga");
  const PlannerSpec b = PlannerSpec::parse("saga+check+oracle+guide");
  EXPECT_TRUE(b.guide && b.check && b.oracle);
  EXPECT_TRUE(PlannerSpec::parse("expert+guide").is_expert());
  EXPECT_FALSE(PlannerSpec::parse("saga+check").guide);
  EXPECT_THROW(PlannerSpec::parse("+guide"), Error);
  EXPECT_THROW(PlannerSpec::parse("saga+guide+guide"), Error);
  EXPECT_NE(saga::testing::error_message([] { builtin_planners().check(PlannerSpec::parse("fast-planner+guide")); })
                .find("own map"),
            std::string::npos);
  const FlightStackConfig plain = read_flight_stack_config(Config::from_string("arrival: {enabled: false}", "t.yaml"));
  EXPECT_EQ(wrap_flight_stack(std::make_unique<testing::ScriptedPlanner>(), true, plain, 4.0, true)->name(),
            "scripted+guide+check");
  EXPECT_EQ(wrap_flight_stack(std::make_unique<testing::ScriptedPlanner>(), false, plain, 4.0, true)->name(),
            "scripted+guide");
  EXPECT_NE(saga::testing::error_message([&] {
              read_flight_stack_config(Config::from_string("guide: {lookahead_m: 0}", "t.yaml"));
            }).find("guide.lookahead_m"),
            std::string::npos);
  EXPECT_NE(saga::testing::error_message([&] {
              read_flight_stack_config(Config::from_string("guide: {look_ahead: 3}", "t.yaml"));
            }).find("look_ahead"),
            std::string::npos);
}

}  // namespace
}  // namespace saga::plan
