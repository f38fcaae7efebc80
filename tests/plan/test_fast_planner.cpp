// Fast-planner's parts: the double integrator's closed-form heuristic, the kinodynamic search
// around a wall and inside a closed box, the optimiser's gradient and result.
#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/mapping/local_esdf.hpp"
#include "saga/plan/classical/fast_optimizer.hpp"
#include "saga/plan/search/kino_astar.hpp"
#include "support/error_message.hpp"
#include "support/occupancy_scenes.hpp"

namespace saga::plan {
namespace {

using mapping::Cell;
using mapping::Occupancy;
using mapping::OccupancyConfig;
using mapping::OccupancyMap;

TEST(DoubleIntegrator, ClosedFormMinimumEqualsANumericalOneOverT) {
  Rng rng(12);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 p0(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-1, 1)), p1(rng.uniform(-5, 5), rng.uniform(-5, 5), 0);
    const Vec3 v0(rng.uniform(-3, 3), rng.uniform(-3, 3), 0), v1 = trial % 2 ? Vec3(rng.uniform(-2, 2), 0, 0) : Vec3::Zero();
    double T = 0;
    const double best = double_integrator_min_cost(p0, v0, p1, v1, 10.0, &T);
    double numeric = std::numeric_limits<double>::infinity();
    for (double t = 0.01; t < 30; t *= 1.0005) numeric = std::min(numeric, double_integrator_cost(p0, v0, p1, v1, t, 10.0));
    EXPECT_NEAR(best, numeric, 1e-4 * (1 + numeric)) << trial;
    EXPECT_NEAR(double_integrator_cost(p0, v0, p1, v1, T, 10.0), best, 1e-9 * (1 + best));
  }
  // The energy term is the integral of |u|^2 of the optimal cubic: rest to rest over 4 m in 2 s,
  // u = 6 dp / T^2 (1 - 2 t / T): 12 |dp|^2 / T^3 = 24.
  EXPECT_NEAR(double_integrator_cost(Vec3::Zero(), Vec3::Zero(), Vec3(4, 0, 0), Vec3::Zero(), 2.0, 0.0), 24.0, 1e-12);
}

OccupancyMap open_map(double inflation = 0.1) { return mapping::testing::centred_map(Vec3(16, 16, 4), inflation); }

KinoSearchOptions search_options() {
  KinoSearchOptions o;
  o.max_vel_mps = 2.0;
  o.max_acc_mps2 = 2.0;
  o.horizon_m = 12.0;
  o.max_expansions = 20000;
  return o;
}

TEST(KinoAstar, ReachesAGoalAroundAWallWithinTheLimitsAndFailsInAClosedBox) {
  OccupancyMap m = open_map();
  // A wall across the straight line at x = 2, y in [-2, 2], all heights of the box.
  for (double y = -2.0; y <= 2.0; y += 0.1)
    for (double z = -0.45; z < 3.5; z += 0.1) m.set(m.cell_of(Vec3(2.0, y, z)), Occupancy::kOccupied);
  State start;
  start.position = Vec3(-2, 0, 1.5);
  const Vec3 goal(5, 0, 1.5);
  const KinoSearchOptions o = search_options();
  const auto path = kino_astar(m, start, goal, o, 0.02);
  ASSERT_TRUE(path.has_value());
  EXPECT_TRUE(path->reached_goal);
  EXPECT_LT((path->samples.back().position - goal).norm(), 1e-6);
  EXPECT_LT(path->samples.back().velocity.norm(), 1e-6);
  double widest = 0;
  for (const State& s : path->samples) {
    EXPECT_FALSE(m.blocked(s.position)) << s.position.transpose();
    EXPECT_LE(s.velocity.cwiseAbs().maxCoeff(), o.max_vel_mps * 1.001);
    EXPECT_LE(s.acceleration.cwiseAbs().maxCoeff(), o.max_acc_mps2 * 1.001);
    widest = std::max(widest, std::abs(s.position.y()));
  }
  EXPECT_GT(widest, 2.0);  // around the wall's end
  // Continuous: samples 0.02 s apart move less than the speed limit allows.
  for (size_t k = 1; k < path->samples.size(); ++k)
    EXPECT_LE((path->samples[k].position - path->samples[k - 1].position).norm(), std::sqrt(3.0) * 2.0 * path->sample_dt + 1e-9);
  // Inside a closed box (walls 1 m around the start): no path.
  OccupancyMap boxed = open_map();
  for (double a = -1.0; a <= 1.0; a += 0.05)
    for (double b = -1.0; b <= 1.0; b += 0.05)
      for (const Vec3& q : {Vec3(-2 + a, 1.0, 1.5 + b), Vec3(-2 + a, -1.0, 1.5 + b), Vec3(-1.0, a, 1.5 + b),
                            Vec3(-3.0, a, 1.5 + b), Vec3(-2 + a, b, 0.5), Vec3(-2 + a, b, 2.5)})
        boxed.set(boxed.cell_of(q), Occupancy::kOccupied);
  EXPECT_FALSE(kino_astar(boxed, start, goal, o).has_value());
  EXPECT_THROW(kino_astar(m, start, Vec3(std::nan(""), 0, 0), o), Error);
}

// A pillar of radius 0.3 m at the origin, its ESDF.
struct PillarScene {
  OccupancyMap map = open_map(0.0);
  mapping::LocalEsdf esdf;
  PillarScene() {
    mapping::testing::mark_pillar(map, 0.0, 0.0, 0.3);
    esdf.compute(map);
  }
};

UniformBspline passing_spline() {  // 0.5 m beside the pillar's centre: 0.2 m from its surface
  State s, e;
  s.position = Vec3(-3, 0.5, 1.5);
  s.velocity = Vec3(2, 0, 0);
  e.position = Vec3(3, 0.5, 1.5);
  e.velocity = Vec3(2, 0, 0);
  return UniformBspline::from_quintic(Quintic(s, e, 3.0), 0.2);
}

TEST(FastOptimizer, EveryCostTermsGradientMatchesFiniteDifferences) {
  const PillarScene scene;
  FastOptions o;
  o.max_vel_mps = 1.0;  // the feasibility terms on
  o.max_acc_mps2 = 0.5;
  o.lambda_feas = 1e-2;
  const FastOptimizer opt(o, scene.esdf);
  Rng rng(5);
  std::vector<Vec3> q = passing_spline().control_points();
  for (auto& c : q) c += Vec3(rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 0.05));
  const Vec3 end(3.1, 0.4, 1.5);
  std::vector<Vec3> g;
  opt.cost(q, 0.2, end, &g);
  for (size_t i = 0; i < q.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double h = 1e-6;
      std::vector<Vec3> qp = q, qm = q;
      qp[i](a) += h, qm[i](a) -= h;
      const double fd = (opt.cost(qp, 0.2, end, nullptr) - opt.cost(qm, 0.2, end, nullptr)) / (2 * h);
      EXPECT_NEAR(g[i](a), i < 3 ? 0.0 : fd, 1e-4 * (1 + std::abs(fd))) << i << " " << a;
    }
}

TEST(FastOptimizer, TheOptimisedSplineIsSmootherAndKeepsItsDistanceFromAPillar) {
  const PillarScene scene;
  FastOptions o;
  o.max_vel_mps = 2.0;
  const FastOptimizer opt(o, scene.esdf);
  // The searched path, wobbling: the spline fitted to it, then optimised.
  UniformBspline searched = passing_spline();
  Rng rng(7);
  for (size_t i = 3; i + 3 < searched.control_points().size(); ++i)
    searched.control_points()[i] += Vec3(0, rng.normal(0, 0.08), rng.normal(0, 0.04));
  int evaluations = 0;
  const UniformBspline b = opt.optimise(searched, &evaluations);
  EXPECT_GT(evaluations, 1);
  EXPECT_LE(evaluations, o.max_evaluations + 1);
  const auto jerk_energy = [](const UniformBspline& s) {
    double e = 0;
    const auto& q = s.control_points();
    for (size_t i = 0; i + 3 < q.size(); ++i) e += (q[i + 3] - 3 * q[i + 2] + 3 * q[i + 1] - q[i]).squaredNorm();
    return e;
  };
  EXPECT_LT(jerk_energy(b), jerk_energy(searched));
  double closest = 1e9;
  for (size_t i = 3; i < b.control_points().size(); ++i) closest = std::min(closest, scene.esdf.distance(b.control_points()[i]));
  EXPECT_GT(closest, 0.4 - 0.05);  // the control points keep d0 = 0.4 m (within the field's resolution)
  EXPECT_LT((b.position(0) - searched.position(0)).norm(), 0.01);  // the re-allocation refits (least squares)
  EXPECT_LE(b.max_axis_velocity(), o.max_vel_mps * 1.1 + 1e-9);
}

TEST(FastOptions, ReaderAndRangesNameTheKey) {
  EXPECT_EQ(read_fast_options(Config()).max_evaluations, 300);
  const auto message = [](const std::string& yaml) {
    return saga::testing::error_message([&] { read_fast_options(Config::from_string(yaml, "t.yaml")); });
  };
  EXPECT_NE(message("fast: {tau_s: 0}").find("fast.tau_s"), std::string::npos);
  EXPECT_NE(message("fast: {realloc_max_ratio: 1}").find("fast.realloc_max_ratio"), std::string::npos);
  EXPECT_NE(message("fast: {taus: 1}").find("unknown key"), std::string::npos);
}

}  // namespace
}  // namespace saga::plan
