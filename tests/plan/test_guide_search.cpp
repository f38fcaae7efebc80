// The guide's search (plan/search/guide_search.hpp): its cost against brute-force Dijkstra on
// seeded grids, the map's projection over the flight band, routes around a wall and through the
// box's edge, the least clearance along a path against brute force.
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

#include "support/guide_paths.hpp"

namespace saga::plan {
namespace {

using saga::testing::near_route;
using saga::testing::path_clearance;
using saga::testing::segment;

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

}  // namespace
}  // namespace saga::plan
