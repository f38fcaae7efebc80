// Ego-planner's parts: A* on the grid against brute-force Dijkstra, the optimiser's cost and
// gradient, a pillar pushed off the path, the refinement's limits, the emergency stop.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <queue>
#include <set>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/classical/ego_optimizer.hpp"
#include "saga/plan/classical/ego_planner.hpp"
#include "saga/plan/search/grid_astar.hpp"
#include "support/error_message.hpp"
#include "support/occupancy_scenes.hpp"

namespace saga::plan {
namespace {

using mapping::Cell;
using mapping::Occupancy;
using mapping::OccupancyConfig;
using mapping::OccupancyMap;

OccupancyMap box_map(const Vec3& size, double inflation = 0.0) {
  OccupancyConfig c;
  c.size_m = size;
  c.inflation_m = inflation;
  OccupancyMap m(c);
  m.move_to(Vec3(0, 0, size.z() / 2));
  return m;
}

// Dijkstra over the 26-connected unblocked cells of the box: the shortest path's length.
double dijkstra(const OccupancyMap& m, const Cell& s, const Cell& g) {
  std::map<std::array<int, 3>, double> dist;
  using E = std::pair<double, std::array<int, 3>>;
  std::priority_queue<E, std::vector<E>, std::greater<>> open;
  dist[{s.x(), s.y(), s.z()}] = 0;
  open.push({0.0, {s.x(), s.y(), s.z()}});
  while (!open.empty()) {
    auto [d, a] = open.top();
    open.pop();
    if (d > dist[a]) continue;
    const Cell c(a[0], a[1], a[2]);
    if (c == g) return d;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Cell n = c + Cell(dx, dy, dz);
          if ((dx == 0 && dy == 0 && dz == 0) || !m.in_box(n) || m.blocked(n)) continue;
          const double nd = d + std::sqrt(dx * dx + dy * dy + dz * dz);
          const std::array<int, 3> k{n.x(), n.y(), n.z()};
          if (!dist.count(k) || nd < dist[k]) dist[k] = nd, open.push({nd, k});
        }
  }
  return std::numeric_limits<double>::infinity();
}

TEST(GridAstar, ShortestPathsEqualDijkstraAndABlockedGoalFails) {
  Rng rng(8);
  for (int trial = 0; trial < 20; ++trial) {
    OccupancyMap m = box_map(Vec3(1.2, 1.2, 0.6));
    for (int k = 0; k < 150; ++k)
      m.set(m.box_min() + Cell(static_cast<int>(rng.below(12)), static_cast<int>(rng.below(12)), static_cast<int>(rng.below(6))),
            Occupancy::kOccupied);
    const Cell s = m.box_min() + Cell(0, 0, 0), g = m.box_min() + Cell(11, 11, 5);
    m.set(s, Occupancy::kFree);
    m.set(g, Occupancy::kFree);
    const auto path = grid_astar(m, s, g);
    const double truth = dijkstra(m, s, g);
    if (!std::isfinite(truth)) {
      EXPECT_FALSE(path.has_value()) << trial;
      continue;
    }
    ASSERT_TRUE(path.has_value()) << trial;
    double length = 0;
    for (size_t k = 1; k < path->size(); ++k) {
      const Cell d = (*path)[k] - (*path)[k - 1];
      EXPECT_LE(d.cwiseAbs().maxCoeff(), 1);
      EXPECT_FALSE(m.blocked((*path)[k]));
      length += d.cast<double>().norm();
    }
    EXPECT_EQ(path->front(), s);
    EXPECT_EQ(path->back(), g);
    EXPECT_NEAR(length, truth, 1e-9) << trial;
  }
  // A goal sealed in a closed box of occupied cells: no path; a blocked goal: none either.
  OccupancyMap m = box_map(Vec3(1.2, 1.2, 0.6));
  const Cell g = m.box_min() + Cell(6, 6, 3);
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (dx || dy || dz) m.set(g + Cell(dx, dy, dz), Occupancy::kOccupied);
  EXPECT_FALSE(grid_astar(m, m.box_min(), g).has_value());
  m.set(g, Occupancy::kOccupied);
  EXPECT_FALSE(grid_astar(m, m.box_min(), g).has_value());
  EXPECT_FALSE(grid_astar(m, m.box_min() - Cell(5, 0, 0), m.box_min()).has_value());  // outside the box
}

// A pillar (a column of occupied cells, radius 0.3 m) on the straight line from (-3, 0) to (3, 0).
OccupancyMap pillar_map() {
  OccupancyMap m = box_map(Vec3(10, 10, 3), 0.1);
  mapping::testing::mark_pillar(m, 0.0, 0.0, 0.3, /*z_from=*/0.05);
  return m;
}

UniformBspline straight_spline() {
  State s, e;
  s.position = Vec3(-3, 0, 1.5);
  s.velocity = Vec3(2, 0, 0);
  e.position = Vec3(3, 0, 1.5);
  e.velocity = Vec3(2, 0, 0);
  return UniformBspline::from_quintic(Quintic(s, e, 3.0), 0.2);
}

TEST(EgoOptimizer, CostGradientMatchesFiniteDifferences) {
  const OccupancyMap m = pillar_map();
  EgoOptions o;
  o.max_vel_mps = 1.0;  // the straight line is too fast: the feasibility terms are on
  o.max_acc_mps2 = 0.5;
  EgoOptimizer opt(o, m);
  const UniformBspline b = straight_spline();
  ASSERT_GT(opt.add_pairs(b.control_points(), b.knot_span()), 0);
  Rng rng(2);
  std::vector<Vec3> q = b.control_points();
  for (auto& c : q) c += Vec3(rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 0.05));
  std::vector<Vec3> g;
  const double f = opt.cost(q, b.knot_span(), &g);
  EXPECT_GT(f, 0);
  for (size_t i = 0; i < q.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double h = 1e-6;
      std::vector<Vec3> qp = q, qm = q;
      qp[i](a) += h, qm[i](a) -= h;
      const double fd = (opt.cost(qp, b.knot_span(), nullptr) - opt.cost(qm, b.knot_span(), nullptr)) / (2 * h);
      const bool fixed = i < 3 || i + 3 >= q.size();
      EXPECT_NEAR(g[i](a), fixed ? 0.0 : fd, 1e-4 * (1 + std::abs(fd))) << i << " " << a;
    }
}

TEST(EgoOptimizer, PushesTheCurveOffAPillarLowersTheCostAndKeepsTheLimits) {
  const OccupancyMap m = pillar_map();
  EgoOptions o;
  o.max_vel_mps = 2.0;
  EgoOptimizer opt(o, m);
  const UniformBspline b = straight_spline();
  ASSERT_TRUE(opt.collides(b));
  const OptimiseResult r = opt.optimise(b);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_FALSE(opt.collides(r.spline));
  EXPECT_GT(r.iterations, 0);
  // Lower than the straight line's cost under the same pairs; around the pillar with room.
  EXPECT_LT(opt.cost(r.spline.control_points(), r.spline.knot_span(), nullptr),
            opt.cost(b.control_points(), b.knot_span(), nullptr));
  double closest = 1e9;
  for (double t = 0; t <= r.spline.duration(); t += 0.01) closest = std::min(closest, r.spline.position(t).head<2>().norm());
  EXPECT_GT(closest, 0.3 + 0.1);  // the pillar and its inflation
  // The ends stay: start and end states of the initial curve.
  EXPECT_LT((r.spline.position(0) - b.position(0)).norm(), 1e-9);
  EXPECT_LT((r.spline.velocity(0) - b.velocity(0)).norm(), 1e-6);
  // Within 5% of the limits after the refinement (per axis, the convex hull).
  EXPECT_LE(r.spline.max_axis_velocity(), o.max_vel_mps * 1.05 + 1e-9);
  EXPECT_LE(r.spline.max_axis_acceleration(), o.max_acc_mps2 * 1.05 + 1e-9);
}

TEST(EgoOptimizer, ARefinementStretchesTimeToTheLimits) {
  OccupancyMap m = box_map(Vec3(10, 10, 3));
  EgoOptions o;
  o.max_vel_mps = 1.0;
  o.max_acc_mps2 = 1.0;
  EgoOptimizer opt(o, m);
  State s, e;
  s.position = Vec3(-3, 0, 1.5);
  e.position = Vec3(3, 0, 1.5);
  const UniformBspline fast = UniformBspline::from_quintic(Quintic(s, e, 2.0), 0.2);  // 3 m/s peaks
  ASSERT_GT(fast.max_axis_velocity(), 2.0);
  const OptimiseResult r = opt.optimise(fast);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_LE(r.spline.max_axis_velocity(), 1.05 + 1e-9);
  EXPECT_LE(r.spline.max_axis_acceleration(), 1.05 + 1e-9);
  EXPECT_GT(r.spline.duration(), fast.duration() * 2);
  EXPECT_LT((r.spline.position(r.spline.duration()) - e.position).norm(), 0.05);
}

TEST(EgoOptions, ReaderAndRangesNameTheKey) {
  EXPECT_EQ(read_ego_options(Config()).local_target_m, 7.5);
  const auto message = [](const std::string& yaml) {
    return saga::testing::error_message([&] { read_ego_options(Config::from_string(yaml, "t.yaml")); });
  };
  EXPECT_NE(message("ego: {max_vel_mps: 0}").find("ego.max_vel_mps"), std::string::npos);
  EXPECT_NE(message("ego: {check_fraction: 2}").find("ego.check_fraction"), std::string::npos);
  EXPECT_NE(message("ego: {lbfgs_memory: 0}").find("ego.lbfgs_memory"), std::string::npos);
  EXPECT_NE(message("ego: {max_vell_mps: 1}").find("unknown key"), std::string::npos);
}

// A level camera looking along +x at the flight height; depth frames made by hand.
world::DepthImage flat(float d) {
  world::DepthImage img;
  img.width = 160, img.height = 96;
  img.depth.assign(160 * 96, d);
  return img;
}

TEST(EgoPlanner, AWallAppearingAheadBrakesBeforeContact) {
  EgoOptions o;
  o.max_vel_mps = 2.0;
  EgoPlanner ego(o, OccupancyConfig{}, world::CameraConfig{});
  // Fly along +x at 2 m/s through open frames; at x = 2 a wall appears 2 m ahead (x = 4).
  const world::DepthImage open = flat(world::DepthImage::kNoHit);
  PlanRequest r;
  r.goal_body = Vec3(30, 0, 0);
  r.velocity_body = Vec3(2, 0, 0);
  double x = 0;
  bool braked = false;
  for (int k = 0; k < 60 && !braked; ++k) {
    const double t = k / 30.0;
    const world::DepthImage wall = flat(static_cast<float>(4.0 - x));
    r.depth = x >= 2.0 ? &wall : &open;
    r.position_world = Vec3(x, 0, 1.5);
    r.time_s = t;
    r.goal_body = Vec3(30 - x, 0, 0);
    const PlanResult res = ego.plan(r);
    ASSERT_EQ(res.status, PlanStatus::kOk) << k;
    EXPECT_GE(res.parts.map_ms, 0.0);
    if (res.best().source == PlanSource::kBrake) {
      braked = true;
      // Stops short of the wall (0.25 m of vehicle radius to spare).
      const Trajectory& b = res.best().trajectory;
      EXPECT_LT(x + b.position(b.duration()).x(), 4.0 - 0.25) << "braked at x = " << x;
      EXPECT_GE(x, 2.0);
    }
    x += 2.0 / 30.0;
  }
  EXPECT_TRUE(braked);
  EXPECT_EQ(ego.name(), "ego-planner");
}

}  // namespace
}  // namespace saga::plan
