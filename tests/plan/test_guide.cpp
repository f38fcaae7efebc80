// The guide (NAME+guide): its search against brute-force Dijkstra on seeded grids, the map's
// projection over the flight band, routes around a wall and through the box's edge, the carrot a
// base planner is given, the stall and its escape, the names.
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

namespace saga::plan {
namespace {

using mapping::Occupancy;
using mapping::OccupancyConfig;
using mapping::OccupancyMap;

// The cost per metre of entering cell k, written out from guide_search.hpp's rules.
double multiplier(const GuideGrid& g, size_t k, const GuideSearchOptions& o, bool avoided, bool switched) {
  double m = 1.0;
  if (g.kind[k] == GuideGrid::Kind::kUnknown) m += o.unknown_cost;
  const double d = g.clearance_m[k];
  if (d < o.hard_clearance_m) m += o.clearance_cost;
  else if (d < o.soft_clearance_m) m += o.clearance_cost * (o.soft_clearance_m - d) / (o.soft_clearance_m - o.hard_clearance_m);
  if (d < g.vehicle_radius_m) m += o.blocked_cost;
  if (avoided) m += o.avoid_cost;
  if (switched) m += o.switch_cost;
  return m;
}

// Within 1.5 cells of the polyline, by every segment's distance.
bool near_route(const GuideGrid& g, const Vec2& p, const std::vector<Vec2>& route) {
  for (size_t i = 0; i + 1 < route.size(); ++i) {
    const Vec2 a = route[i], d = route[i + 1] - a;
    const double u = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    if ((a + u * d - p).norm() <= 1.5 * g.resolution_m) return true;
  }
  return false;
}

// Dijkstra over every cell (no heuristic), the goal beyond the grid reached at its straight
// distance from any cell of an edge it lies beyond: the cheapest route's cost.
double dijkstra(const GuideGrid& g, const Vec2& start, const Vec2& goal, const GuideSearchOptions& o,
                const std::vector<Vec2>& avoid, const std::vector<Vec2>& prefer) {
  const size_t n = g.kind.size();
  const Eigen::Vector2i s = g.cell_of(start), t = g.cell_of(goal);
  const bool beyond = !g.inside(t.x(), t.y());
  std::vector<double> d(n, std::numeric_limits<double>::infinity());
  using E = std::pair<double, size_t>;
  std::priority_queue<E, std::vector<E>, std::greater<>> open;
  d[g.at(s.x(), s.y())] = 0;
  open.push({0.0, g.at(s.x(), s.y())});
  double best = std::numeric_limits<double>::infinity();
  while (!open.empty()) {
    auto [dk, k] = open.top();
    open.pop();
    if (dk > d[k]) continue;
    const int ix = static_cast<int>(k % g.nx), iy = static_cast<int>(k / g.nx);
    const Vec2 hi = g.origin + g.resolution_m * Vec2(g.nx, g.ny);
    if (beyond && ((ix == 0 && goal.x() < g.origin.x()) || (iy == 0 && goal.y() < g.origin.y()) ||
                   (ix == g.nx - 1 && goal.x() > hi.x()) || (iy == g.ny - 1 && goal.y() > hi.y())))
      best = std::min(best, dk + (g.centre(ix, iy) - goal).norm());
    if (!beyond && ix == t.x() && iy == t.y()) return dk;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !g.inside(ix + dx, iy + dy)) continue;
        const size_t m = g.at(ix + dx, iy + dy);
        if (g.kind[m] == GuideGrid::Kind::kObstacle) continue;
        if (dx && dy && (g.kind[g.at(ix + dx, iy)] == GuideGrid::Kind::kObstacle ||
                         g.kind[g.at(ix, iy + dy)] == GuideGrid::Kind::kObstacle))
          continue;
        bool avoided = false;
        for (const Vec2& a : avoid) avoided = avoided || (g.centre(ix + dx, iy + dy) - a).norm() <= o.avoid_radius_m;
        const bool off = !prefer.empty() && !near_route(g, g.centre(ix + dx, iy + dy), prefer);
        const double c = dk + g.resolution_m * std::hypot(dx, dy) * multiplier(g, m, o, avoided, off);
        if (c < d[m]) d[m] = c, open.push({c, m});
      }
  }
  return best;
}

TEST(GuideSearch, CostMatchesBruteForceDijkstraOnSeededGrids) {
  Rng rng(44);
  GuideSearchOptions o;
  int found = 0, beyond = 0;
  for (int trial = 0; trial < 60; ++trial) {
    GuideGrid g;
    g.resolution_m = 0.25;
    g.origin = Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3));
    g.nx = 12 + static_cast<int>(rng.uniform(0, 12));
    g.ny = 12 + static_cast<int>(rng.uniform(0, 12));
    g.kind.resize(static_cast<size_t>(g.nx * g.ny));
    g.clearance_m.resize(g.kind.size());
    for (size_t k = 0; k < g.kind.size(); ++k) {
      const double u = rng.uniform(0, 1);
      g.kind[k] = u < 0.2 ? GuideGrid::Kind::kObstacle : u < 0.45 ? GuideGrid::Kind::kUnknown : GuideGrid::Kind::kFree;
      g.clearance_m[k] = g.kind[k] == GuideGrid::Kind::kObstacle ? 0.0f : static_cast<float>(rng.uniform(0, 1.2));
    }
    const Vec2 start = g.centre(static_cast<int>(rng.uniform(0, g.nx)), static_cast<int>(rng.uniform(0, g.ny)));
    // Half the goals inside the grid, half beyond its edge.
    const bool out = trial % 2 == 1;
    Vec2 goal = out ? g.origin + Vec2(rng.uniform(-10, 20), g.ny * g.resolution_m + rng.uniform(0.5, 8))
                    : g.centre(static_cast<int>(rng.uniform(0, g.nx)), static_cast<int>(rng.uniform(0, g.ny)));
    const Eigen::Vector2i gc = g.cell_of(goal);
    if (!out) g.kind[g.at(gc.x(), gc.y())] = GuideGrid::Kind::kFree;  // a reachable goal cell, maybe walled in
    std::vector<Vec2> avoid;
    if (trial % 3 == 0) avoid.push_back(g.centre(g.nx / 2, g.ny / 2));
    std::vector<Vec2> prefer;  // a route flown so far: a random polyline across the grid
    if (trial % 4 >= 2)
      for (int i = 0; i < 4; ++i) prefer.push_back(g.origin + Vec2(rng.uniform(0, g.nx * 0.25), rng.uniform(0, g.ny * 0.25)));
    const double truth = dijkstra(g, start, goal, o, avoid, prefer);
    const std::optional<GuideRoute> r = guide_search(g, start, goal, o, avoid, prefer);
    ASSERT_EQ(r.has_value(), std::isfinite(truth)) << "trial " << trial;
    if (!r) continue;
    ++found;
    beyond += r->through_edge;
    EXPECT_EQ(r->through_edge, out);
    EXPECT_NEAR(r->cost, truth, 1e-9 * (1 + truth)) << "trial " << trial;
    EXPECT_GE(r->cost, r->length_m - 1e-9);
    EXPECT_GE(r->length_m, (goal - start).norm() - g.resolution_m);
    if (out || g.kind[g.at(gc.x(), gc.y())] != GuideGrid::Kind::kObstacle) EXPECT_EQ(r->points.back(), goal);
    for (size_t i = 1; i + 1 < r->points.size(); ++i) {  // every cell it enters is no obstacle
      const Eigen::Vector2i c = g.cell_of(r->points[i]);
      if (g.inside(c.x(), c.y())) {
        EXPECT_NE(g.kind[g.at(c.x(), c.y())], GuideGrid::Kind::kObstacle) << "trial " << trial;
      }
    }
  }
  EXPECT_GE(found, 30);  // most trials have a route: the comparison is not vacuous
  EXPECT_GE(beyond, 10);
}

OccupancyMap box_map() { return mapping::testing::centred_map(Vec3(12, 12, 5), 0.25); }

TEST(GuideSearch, ProjectsOnlyTheFlightBand) {
  OccupancyMap m = box_map();
  mapping::testing::mark_pillar(m, 3.0, 0.0, 0.3, 0.0, 3.0);  // through the band
  m.set(m.cell_of(Vec3(-3, 2, 3.5)), Occupancy::kOccupied);   // above it (1.5 + 0.6)
  m.set(m.cell_of(Vec3(-3, -2, 0.05)), Occupancy::kOccupied); // the ground, below it
  m.set(m.cell_of(Vec3(1, 1, 1.5)), Occupancy::kFree);
  GuideSearchOptions o;
  const GuideGrid g = project_map(m, 1.5, o);
  EXPECT_EQ(g.nx, 60);
  EXPECT_EQ(g.ny, 60);
  const auto kind = [&](double x, double y) {
    const Eigen::Vector2i c = g.cell_of(Vec2(x, y));
    return g.kind[g.at(c.x(), c.y())];
  };
  EXPECT_EQ(kind(3.0, 0.0), GuideGrid::Kind::kObstacle);
  EXPECT_EQ(kind(-3.0, 2.0), GuideGrid::Kind::kUnknown);
  EXPECT_EQ(kind(-3.0, -2.0), GuideGrid::Kind::kUnknown);
  EXPECT_EQ(kind(1.0, 1.0), GuideGrid::Kind::kFree);
  // The clearance falls towards the pillar (edge at 0.3 m from its axis) and is capped far off.
  const Eigen::Vector2i near = g.cell_of(Vec2(3.0, 0.9)), far = g.cell_of(Vec2(-4, -4));
  EXPECT_LT(g.clearance_m[g.at(near.x(), near.y())], 0.75);
  EXPECT_GT(g.clearance_m[g.at(near.x(), near.y())], 0.25);
  EXPECT_FLOAT_EQ(g.clearance_m[g.at(far.x(), far.y())], static_cast<float>(o.soft_clearance_m));
  EXPECT_THROW(project_map(m, std::nan(""), o), Error);
  // A fence: what lies outside it is an obstacle.
  GuideSearchOptions fenced = o;
  fenced.fence = {-2.0, -6.0, 6.0, 6.0};
  const GuideGrid f = project_map(m, 1.5, fenced);
  const Eigen::Vector2i out = f.cell_of(Vec2(-3.0, -2.0)), in = f.cell_of(Vec2(1.0, 1.0));
  EXPECT_EQ(f.kind[f.at(out.x(), out.y())], GuideGrid::Kind::kObstacle);
  EXPECT_EQ(f.kind[f.at(in.x(), in.y())], GuideGrid::Kind::kFree);
  fenced.fence = {1.0, 0.0, 0.0, 1.0};
  EXPECT_NE(saga::testing::error_message([&] { fenced.validate(); }).find("x_min < x_max"), std::string::npos);
  fenced.fence = {1.0, 0.0};
  EXPECT_NE(saga::testing::error_message([&] { fenced.validate(); }).find("guide.fence"), std::string::npos);
}

TEST(GuideSearch, RoutesAroundAWallAndOnThroughTheEdge) {
  OccupancyMap m = box_map();
  // Known free everywhere in the band, then a wall across the way at x = 3 from y = -3 to 3.
  for (double x = -5.9; x < 6; x += 0.1)
    for (double y = -5.9; y < 6; y += 0.1) m.set(m.cell_of(Vec3(x, y, 1.5)), Occupancy::kFree);
  GuideSearchOptions o;
  const Vec2 start(0, 0), goal(30, 0);
  std::optional<GuideRoute> open = guide_search(project_map(m, 1.5, o), start, goal, o);
  ASSERT_TRUE(open);
  EXPECT_TRUE(open->through_edge);
  EXPECT_NEAR(open->length_m, 30.0, 0.3);  // straight on
  for (double y = -3; y <= 3; y += 0.05)
    for (double z = 0.55; z < 2.5; z += 0.1) m.set(m.cell_of(Vec3(3.0, y, z)), Occupancy::kOccupied);
  const GuideGrid g = project_map(m, 1.5, o);
  const std::optional<GuideRoute> r = guide_search(g, start, goal, o);
  ASSERT_TRUE(r);
  double widest = 0.0;
  for (const Vec2& p : r->points) {
    if (std::abs(p.x() - 3.0) < 0.3) widest = std::max(widest, std::abs(p.y()));
    const Eigen::Vector2i c = g.cell_of(p);
    if (g.inside(c.x(), c.y())) EXPECT_GE(g.clearance_m[g.at(c.x(), c.y())], 0.25f);
  }
  EXPECT_GT(widest, 3.2);  // past the wall's end, not through it
  EXPECT_GT(r->length_m, open->length_m + 0.5);
  // Avoiding the wall's upper end sends the route round the lower one.
  const std::optional<GuideRoute> avoided =
      guide_search(g, start, goal, o, {r->points[r->points.size() / 4]});
  ASSERT_TRUE(avoided);
  // The way round the upper end, preferred, is kept although the lower one costs the same; without
  // the preference the search takes whichever it takes.
  const auto upper = [](const GuideRoute& x) {
    double y = 0;
    for (const Vec2& p : x.points) y += p.y();
    return y > 0;
  };
  GuideRoute mirrored = *r;
  for (Vec2& p : mirrored.points) p.y() = -p.y();
  for (const GuideRoute* kept : {static_cast<const GuideRoute*>(&*r), static_cast<const GuideRoute*>(&mirrored)}) {
    const std::optional<GuideRoute> again = guide_search(g, start, goal, o, {}, kept->points);
    ASSERT_TRUE(again);
    EXPECT_EQ(upper(*again), upper(*kept));
  }
  // Walled off from the side the goal lies beyond, there is no route: the straight run from
  // another edge would cross the grid (and the wall) again.
  OccupancyMap walled = box_map();
  for (double y = -5.95; y < 6; y += 0.05)
    for (double z = 0.55; z < 2.5; z += 0.1) walled.set(walled.cell_of(Vec3(2.0, y, z)), Occupancy::kOccupied);
  EXPECT_FALSE(guide_search(project_map(walled, 1.5, o), start, goal, o));
  // A goal inside an obstacle in the box: the route ends at its nearest free cell.
  OccupancyMap blocked = box_map();
  mapping::testing::mark_pillar(blocked, 4.0, 0.0, 1.0, 0.0, 3.0);
  const GuideGrid bg = project_map(blocked, 1.5, o);
  const std::optional<GuideRoute> to_pillar = guide_search(bg, start, Vec2(4.0, 0.0), o);
  ASSERT_TRUE(to_pillar);
  const Eigen::Vector2i end = bg.cell_of(to_pillar->points.back());
  EXPECT_NE(bg.kind[bg.at(end.x(), end.y())], GuideGrid::Kind::kObstacle);
  EXPECT_LT((to_pillar->points.back() - Vec2(4.0, 0.0)).norm(), 1.3);
  // A grid finer than the map's cells is refused (its cells between the map's would stay unknown).
  GuideSearchOptions fine = o;
  fine.resolution_m = 0.05;
  EXPECT_NE(saga::testing::error_message([&] { project_map(blocked, 1.5, fine); }).find("map.resolution_m"),
            std::string::npos);
  // A start walled in all round has no route.
  OccupancyMap closed = box_map();
  for (double a = 0; a < 2 * kPi; a += 0.02) closed.set(closed.cell_of(Vec3(2 * std::cos(a), 2 * std::sin(a), 1.5)), Occupancy::kOccupied);
  EXPECT_FALSE(guide_search(project_map(closed, 1.5, o), start, goal, o));
  GuideSearchOptions bad;
  bad.soft_clearance_m = 0.1;
  EXPECT_NE(saga::testing::error_message([&] { bad.validate(); }).find("guide.soft_clearance_m"), std::string::npos);
}

// Records the goal it was asked for; one straight candidate towards it.
class GoalRecorder final : public Planner {
 public:
  PlanResult plan(const PlanRequest& r) override {
    if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay_ms));
    goals.push_back(r.goal_body);
    PlanResult res;
    Candidate c;
    c.anchor = 3;
    c.trajectory = testing::straight(2.0 * r.goal_body.normalized());
    res.candidates.push_back(c);
    res.chosen = 0;
    return res;
  }
  std::string name() const override { return "recorder"; }
  std::vector<Vec3> goals;
  double delay_ms = 0.0;  // the time a plan takes
};

struct Guided {
  GoalRecorder* recorder;
  std::unique_ptr<GuidedPlanner> planner;
};

Guided guided(const GuideOptions& o = {}) {
  auto base = std::make_unique<GoalRecorder>();
  Guided g{base.get(), nullptr};
  g.planner = std::make_unique<GuidedPlanner>(std::move(base), o, OccupancyConfig{}, world::CameraConfig{}, MotionLimits{});
  return g;
}

PlanRequest request(const world::DepthImage& depth, const testing::Scene& scene, const Vec3& goal_world, double t) {
  PlanRequest r;
  r.depth = &depth;
  r.position_world = scene.pose.position;
  r.R_wb = Eigen::AngleAxisd(scene.pose.yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  r.goal_body = r.R_wb.transpose() * (goal_world - scene.pose.position);
  r.time_s = t;
  return r;
}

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

// Whether the default options changed by `change` are refused with a message naming `key`.
bool refused(const std::function<void(GuideOptions&)>& change, const char* key) {
  GuideOptions o;
  change(o);
  return saga::testing::error_message([&] { o.validate(); }).find(key) != std::string::npos;
}

// The smallest clearance a world-frame path keeps from the obstacle cells of `g` (brute force
// over every obstacle cell, to its square's nearest point), and whether it enters one.
double path_clearance(const GuideGrid& g, const std::vector<Vec2>& path) {
  double least = std::numeric_limits<double>::infinity();
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      if (g.kind[g.at(ix, iy)] != GuideGrid::Kind::kObstacle) continue;
      const Vec2 lo = g.origin + g.resolution_m * Vec2(ix, iy), hi = lo + Vec2::Constant(g.resolution_m);
      for (const Vec2& p : path) least = std::min(least, (p - p.cwiseMax(lo).cwiseMin(hi)).norm());
    }
  return least;
}

std::vector<Vec2> segment(const Vec2& a, const Vec2& b, int samples = 200) {
  std::vector<Vec2> s;
  for (int i = 0; i <= samples; ++i) s.push_back(a + (b - a) * (static_cast<double>(i) / samples));
  return s;
}

TEST(GuideSearch, LeastClearanceAlongAPathMatchesBruteForceOnSeededMaps) {
  // Seeded pillar maps projected at 0.2 m; random segments. The cells' clearance along a path
  // is the points' true distance from the obstacle cells (brute force) within a cell's
  // half-diagonal and the projection's rounding, where that is below the cap.
  const GuideSearchOptions o;
  Rng rng(4401);
  for (int trial = 0; trial < 20; ++trial) {
    OccupancyMap map = mapping::testing::centred_map(Vec3(16, 16, 5), 0.25);
    for (int k = 0; k < 12; ++k) {
      const Vec3 d = testing::uniform3(rng, -6, 6, -6, 6, 0.1, 0.6);
      mapping::testing::mark_pillar(map, d.x(), d.y(), d.z(), 0.0, 3.0);
    }
    const GuideGrid g = project_map(map, 1.5, o);
    for (int s = 0; s < 10; ++s) {
      const Vec3 a = testing::uniform3(rng, -7, 7, -7, 7, 0, 1), b = testing::uniform3(rng, -7, 7, -7, 7, 0, 1);
      const std::vector<Vec2> path = segment(a.head<2>(), b.head<2>(), 400);
      const double cells = least_clearance(g, path), truth = std::min(path_clearance(g, path), o.soft_clearance_m);
      EXPECT_NEAR(cells, truth, 0.2) << trial << " " << s;
      if (truth == 0.0) EXPECT_EQ(cells, 0.0);  // through an obstacle cell
    }
  }
  // Off the grid nothing counts; an empty grid is clear.
  EXPECT_EQ(least_clearance(GuideGrid(), {Vec2(0, 0)}), std::numeric_limits<double>::infinity());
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
  EXPECT_NE(saga::testing::error_message([] { PlannerSpec::parse("fast-planner+guide"); }).find("own map"),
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
