#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/privileged/expert_planner.hpp"
#include "saga/plan/privileged/oracle_scored_planner.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::plan {
namespace {

PlanRequest request_at(const world::World& w, const Pose& pose, const Vec3& v_body, const Vec3& goal_world) {
  PlanRequest r;
  r.world = &w;
  r.position_world = pose.position;
  r.R_wb = world_from_body(pose);
  r.velocity_body = v_body;
  r.goal_body = r.R_wb.transpose() * (goal_world - pose.position);
  return r;
}

TEST(ExpertPlanner, ChoosesTheCheapestCandidateOfItsGridByBruteForce) {
  const world::GeometricWorld w(world::generate_pillars(world::PillarsConfig{}, 1234));
  ExpertPlannerOptions o;
  o.refine_steps = 2;
  o.radius_u = {0.0, 1.0};
  o.speed_u = {0.5};
  ExpertPlanner p(o);
  const AnchorLattice lattice(o.lattice);
  const double T = horizon_s(o.lattice, o.limits);
  Rng rng(3);
  for (int trial = 0; trial < 8; ++trial) {
    Pose pose;
    pose.position = Vec3(rng.uniform(-30, 30), rng.uniform(-15, 15), rng.uniform(1, 3));
    pose.yaw_rad = rng.uniform(-3, 3);
    pose.roll_rad = rng.normal(0, 0.1);
    const Vec3 v(rng.uniform(0, 5), rng.normal(0, 1), rng.normal(0, 0.5));
    const PlanRequest r = request_at(w, pose, v, Vec3(35, 0, 1.5));
    const PlanResult res = p.plan(r);
    ASSERT_EQ(res.status, PlanStatus::kOk);
    ASSERT_EQ(res.candidates.size(), 15u);
    double best = std::numeric_limits<double>::infinity();
    State start;
    start.velocity = v;
    for (int i = 0; i < 15; ++i) {
      double anchor_best = std::numeric_limits<double>::infinity();
      for (double u0 : {-1.0, 1.0})
        for (double u1 : {-1.0, 1.0})
          for (double u2 : {0.0, 1.0}) {
            AnchorOutput u = AnchorOutput::Zero();
            u << u0, u1, u2, 0.5, 0, 0, 0, 0, 0;
            const Quintic q(start, decode_anchor(lattice.anchor(i), u, o.lattice, o.limits), T);
            const double J = trajectory_cost(q, r.goal_body, r.R_wb, r.position_world, o.weights,
                                             [&w](const Vec3& x) { return w.distance(x); }).total;
            anchor_best = std::min(anchor_best, J);
          }
      EXPECT_NEAR(res.candidates[i].score, anchor_best, 1e-9) << "anchor " << i;
      // The candidate's trajectory is the one its score was computed for.
      const double J = trajectory_cost(res.candidates[i].trajectory.quintic(), r.goal_body, r.R_wb, r.position_world, o.weights,
                                       [&w](const Vec3& x) { return w.distance(x); }).total;
      EXPECT_NEAR(J, anchor_best, 1e-9);
      best = std::min(best, anchor_best);
    }
    EXPECT_EQ(res.best().score, best);
  }
}

TEST(ExpertPlanner, GoesAroundAPillarOnTheGoalLine) {
  world::MapSpec m;
  m.bounds = {Vec3(-40, -20, 0), Vec3(40, 20, 6)};
  m.obstacles.emplace_back(world::Cylinder{Vec3(4, 0, 0), Vec3(4, 0, 8), 0.5});
  const world::GeometricWorld w(m);
  ExpertPlanner p(ExpertPlannerOptions{});
  Pose pose;
  pose.position = Vec3(0, 0, 2.5);
  const PlanResult res = p.plan(request_at(w, pose, Vec3(3, 0, 0), Vec3(30, 0, 2.5)));
  ASSERT_EQ(res.status, PlanStatus::kOk);
  double clearance = std::numeric_limits<double>::infinity();
  const Quintic& q = res.best().trajectory.quintic();
  for (int k = 0; k <= 100; ++k) clearance = std::min(clearance, w.distance(pose.position + q.position(q.duration() * k / 100)));
  EXPECT_GT(clearance, 0.6);
  EXPECT_GT(q.position(q.duration()).x(), 4.0);  // past the pillar, not stopped before it
  // Without the pillar the straight, level anchor wins.
  world::MapSpec open = m;
  open.obstacles.clear();
  const world::GeometricWorld empty(open);
  const PlanResult free = p.plan(request_at(empty, pose, Vec3(3, 0, 0), Vec3(30, 0, 2.5)));
  EXPECT_EQ(free.chosen, 7);
}

TEST(ExpertPlanner, TimeScalingKeepsTheGeometryAndStretchesTheHorizon) {
  const world::GeometricWorld w(world::generate_pillars(world::PillarsConfig{}, 99));
  ExpertPlannerOptions o;
  ExpertPlanner fast(o);
  o.speed_mps = 3.0;  // half the training speed
  ExpertPlanner slow(o);
  Pose pose;
  pose.position = Vec3(-30, 0, 1.5);
  const PlanResult a = fast.plan(request_at(w, pose, Vec3(4, 0, 0), Vec3(35, 0, 1.5)));
  const PlanResult b = slow.plan(request_at(w, pose, Vec3(2, 0, 0), Vec3(35, 0, 1.5)));
  ASSERT_EQ(a.chosen, b.chosen);
  EXPECT_NEAR(b.best().trajectory.duration(), 2.0 * a.best().trajectory.duration(), 1e-12);
  EXPECT_NEAR((a.best().terminal_body.position - b.best().terminal_body.position).norm(), 0.0, 1e-9);
  EXPECT_NEAR((a.best().terminal_body.velocity - 2.0 * b.best().terminal_body.velocity).norm(), 0.0, 1e-9);
}

TEST(ExpertPlanner, NeedsTheWorldAndFiniteInput) {
  ExpertPlanner p(ExpertPlannerOptions{});
  PlanRequest r;
  EXPECT_THROW(p.plan(r), Error);
  world::MapSpec m;
  m.bounds = {Vec3(-10, -10, 0), Vec3(10, 10, 6)};
  const world::GeometricWorld w(m);
  r.world = &w;
  r.velocity_body.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(p.plan(r), Error);
  ExpertPlannerOptions bad;
  bad.speed_u.clear();
  EXPECT_THROW(ExpertPlanner{bad}, Error);
}

// Two fixed candidates at half the training speed: straight through a pillar (scored best by the
// planner itself) and to the left of it.
class TwoCandidates final : public Planner {
 public:
  PlanResult plan(const PlanRequest& r) override {
    PlanResult res;
    for (const Vec3& end : {Vec3(10, 0, 0), Vec3(9, 4, 0)}) {
      Candidate c;
      c.anchor = static_cast<int>(res.candidates.size());
      c.terminal_body.position = end;
      c.terminal_body.velocity = 3.0 * end.normalized();
      State start;
      start.velocity = r.velocity_body;
      c.trajectory = Quintic(start, c.terminal_body, 10.0 / 3.0);
      c.score = c.anchor;  // the straight one looks best
      res.candidates.push_back(c);
    }
    res.chosen = 0;
    return res;
  }
  std::string name() const override { return "two"; }
};

TEST(OracleScoredPlanner, RanksTheBaseCandidatesByTheTrueCostAtTheTrainingSpeed) {
  world::MapSpec m;
  m.bounds = {Vec3(-40, -20, 0), Vec3(40, 20, 6)};
  m.obstacles.emplace_back(world::Cylinder{Vec3(5, 0, 0), Vec3(5, 0, 8), 0.5});
  const world::GeometricWorld w(m);
  const MotionLimits trained;  // 6 m/s
  const CostWeights weights;
  OracleScoredPlanner p(std::make_unique<TwoCandidates>(), trained, weights, 3.0);
  EXPECT_EQ(p.name(), "two+oracle");
  Pose pose;
  pose.position = Vec3(0, 0, 2.5);
  const PlanRequest r = request_at(w, pose, Vec3(3, 0, 0), Vec3(30, 0, 2.5));
  const PlanResult res = p.plan(r);
  ASSERT_EQ(res.chosen, 1);
  for (const Candidate& c : res.candidates) {
    // The same geometry flown twice as fast: v * 2, a * 4, T / 2.
    State s0, s1;
    s0.velocity = 2.0 * r.velocity_body;
    s1 = c.terminal_body;
    s1.velocity *= 2.0;
    const Quintic fast(s0, s1, 10.0 / 6.0);
    const double J = trajectory_cost(fast, r.goal_body, r.R_wb, r.position_world, weights,
                                     [&w](const Vec3& x) { return w.distance(x); }).total;
    EXPECT_NEAR(c.score, J, 1e-9);
  }
  EXPECT_THROW(p.plan(PlanRequest{}), Error);
}

}  // namespace
}  // namespace saga::plan
