// The planning side of the receding-horizon loop a vehicle and the simulator share.
#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/flight/pilot.hpp"
#include "support/error_message.hpp"

namespace saga::plan {
namespace {

TEST(StartState, EachPolicyPicksTheReferenceOrTheMeasurementAsItsBoundsSay) {
  const auto same = [](const VehicleState& a, const VehicleState& b) {
    return a.position == b.position && a.velocity == b.velocity && a.acceleration == b.acceleration;
  };
  Rng rng(29);
  int reanchored = 0;
  for (int k = 0; k < 500; ++k) {
    TrackingCommand ref;
    ref.position = Vec3(rng.normal(0, 10), rng.normal(0, 10), rng.normal(2, 1));
    ref.velocity = Vec3(rng.normal(0, 3), rng.normal(0, 3), rng.normal(0, 1));
    ref.acceleration = Vec3(rng.normal(0, 2), rng.normal(0, 2), rng.normal(0, 1));
    const VehicleState reference{ref.position, ref.velocity, ref.acceleration};
    VehicleState measured = reference;
    measured.position += Vec3(rng.normal(0, 0.4), rng.normal(0, 0.4), rng.normal(0, 0.2));
    measured.velocity += Vec3(rng.normal(0, 0.7), rng.normal(0, 0.7), rng.normal(0, 0.3));
    measured.acceleration += Vec3(rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 1));
    StartPolicy p;
    p.reanchor_position_m = rng.uniform(0.1, 1.0);
    p.reanchor_velocity_mps = rng.uniform(0.2, 2.0);
    p.from = PlanFrom::kReference;
    EXPECT_TRUE(same(start_state(p, ref, measured).state, reference));
    EXPECT_FALSE(start_state(p, ref, measured).measured);
    p.from = PlanFrom::kOdometry;
    EXPECT_TRUE(same(start_state(p, ref, measured).state, measured));
    EXPECT_TRUE(start_state(p, ref, measured).measured);
    // Re-anchoring: the measurement exactly when either error is past its bound.
    p.from = PlanFrom::kReanchor;
    const bool off = (measured.position - reference.position).norm() > p.reanchor_position_m ||
                     (measured.velocity - reference.velocity).norm() > p.reanchor_velocity_mps;
    const StartState s = start_state(p, ref, measured);
    EXPECT_EQ(s.measured, off);
    EXPECT_TRUE(same(s.state, off ? measured : reference));
    reanchored += off;
  }
  EXPECT_GT(reanchored, 50);  // both branches were exercised
  EXPECT_LT(reanchored, 450);
}

TEST(StartState, NamesAndBoundsAreChecked) {
  for (const PlanFrom p : {PlanFrom::kReference, PlanFrom::kOdometry, PlanFrom::kReanchor})
    EXPECT_EQ(parse_plan_from(to_string(p)), p);
  try {
    parse_plan_from("measured", "~plan_from");
    FAIL() << "an unknown policy was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("~plan_from must be reference, odometry or reanchor, got 'measured'"),
              std::string::npos)
        << e.what();
  }
  StartPolicy p;
  p.validate();
  for (const double bad : {0.0, -1.0, std::nan(""), 1e9}) {
    p.reanchor_velocity_mps = bad;
    EXPECT_THROW(p.validate(), Error);
  }
  p.reanchor_velocity_mps = 1.0;
  p.reanchor_position_m = std::nan("");
  try {
    p.validate("episode.");
    FAIL() << "NaN was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("episode.reanchor_position_m must be in (0, 100] m"), std::string::npos) << e.what();
  }
  // A measurement that is not finite is off every bound: handed on, for the planner to refuse.
  p = StartPolicy{};
  p.from = PlanFrom::kReanchor;
  VehicleState nan_state;
  nan_state.position.x() = std::nan("");
  EXPECT_TRUE(start_state(p, TrackingCommand{}, nan_state).measured);
}

TEST(ReplanClock, OneFramePerPeriodOverAnyTickRate) {
  // 30 Hz frames over 50 Hz control ticks: 30 frames in each second, the first at t = 0.
  ReplanClock clock(30.0);
  int frames = 0;
  for (int k = 0; k < 50 * 10; ++k) frames += clock.due(k / 50.0);
  EXPECT_EQ(frames, 300);
  ReplanClock once(30.0);
  EXPECT_TRUE(once.due(0.0));
  EXPECT_FALSE(once.due(0.02));
  EXPECT_TRUE(once.due(0.04));
  EXPECT_THROW(ReplanClock(0.0), Error);
  EXPECT_THROW(ReplanClock(std::nan("")), Error);
}

TEST(FlownTrajectory, SamplesTheBodyPathInTheWorldAndHoldsItsEndAtRest) {
  State s, e;
  e.position = Vec3(4, 0, 0);
  e.velocity = Vec3(1, 0, 0);
  FlownTrajectory f{Quintic(s, e, 2.0), rot_z(kPi / 2), Vec3(10, 20, 1), 5.0};
  const TrackingCommand mid = f.sample(6.0);
  const Vec3 p = f.body.position(1.0);
  EXPECT_LT((mid.position - Vec3(10 - p.y(), 20 + p.x(), 1 + p.z())).norm(), 1e-12);  // body x is world y
  EXPECT_LT((mid.velocity - rot_z(kPi / 2) * f.body.velocity(1.0)).norm(), 1e-12);
  const TrackingCommand after = f.sample(9.0);
  EXPECT_LT((after.position - Vec3(10, 24, 1)).norm(), 1e-12);
  EXPECT_EQ(after.velocity, Vec3::Zero());
  EXPECT_EQ(after.acceleration, Vec3::Zero());
}

// Flies 2 m straight along body x in 1 s, or fails when told to; counts plans and resets.
class StepPlanner final : public Planner {
 public:
  PlanResult plan(const PlanRequest& r) override {
    ++plans;
    last = r;
    PlanResult res;
    if (fail) {
      res.status = PlanStatus::kNoFeasibleCandidate;
      return res;
    }
    State start, end;
    start.velocity = r.velocity_body;
    end.position = Vec3(nan_end ? 1e308 : 2.0, 0, 0);  // 1e308: its polynomial overflows to inf
    Candidate c;
    c.trajectory = Quintic(start, end, 1.0);
    res.candidates.push_back(c);
    res.chosen = 0;
    res.look_yaw_rad = look;
    return res;
  }
  std::string name() const override { return "step"; }
  void reset() override { ++resets; }
  int plans = 0, resets = 0;
  bool fail = false;
  bool nan_end = false;  // an ok plan whose trajectory is not finite
  double look = std::nan("");
  PlanRequest last;
};

TEST(Pilot, HoversUntilThePlanFliesItAndKeepsItWhenAPlanFails) {
  StepPlanner planner;
  Pilot pilot(planner, YawConfig{}, Vec3(1, 2, 3), 0.0);
  EXPECT_EQ(planner.resets, 1);  // a new flight
  EXPECT_FALSE(pilot.flying());
  EXPECT_EQ(pilot.reference(5.0).position, Vec3(1, 2, 3));
  world::DepthImage depth;
  // The request in the body frame (yawed 90 deg left): the goal 10 m along world +y is body +x.
  const Mat3 R = rot_z(kPi / 2);
  const auto r = pilot.replan(1.0, depth, VehicleState{Vec3(1, 2, 3), Vec3(0, 1, 0), Vec3::Zero()}, R, Vec3(1, 12, 3));
  ASSERT_TRUE(r.has_value());
  EXPECT_LT((planner.last.goal_body - Vec3(10, 0, 0)).norm(), 1e-12);
  EXPECT_LT((planner.last.velocity_body - Vec3(1, 0, 0)).norm(), 1e-12);
  EXPECT_EQ(planner.last.time_s, 1.0);
  EXPECT_TRUE(pilot.flying());
  EXPECT_LT((pilot.reference(2.0).position - Vec3(1, 4, 3)).norm(), 1e-12);  // its end, 2 m along world +y
  // A failed plan leaves the trajectory as it was.
  planner.fail = true;
  pilot.replan(1.5, depth, VehicleState{Vec3(1, 3, 3)}, R, Vec3(1, 12, 3));
  EXPECT_LT((pilot.reference(2.0).position - Vec3(1, 4, 3)).norm(), 1e-12);
  // An ok plan whose trajectory is not finite is the planner's error, and is not flown.
  planner.fail = false;
  planner.nan_end = true;
  const auto bad = pilot.replan(1.6, depth, VehicleState{Vec3(1, 3, 3)}, R, Vec3(1, 12, 3));
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->status, PlanStatus::kPlannerError);
  EXPECT_EQ(bad->error, "step returned a trajectory that is not finite (NaN or inf)");
  EXPECT_LT((pilot.reference(2.0).position - Vec3(1, 4, 3)).norm(), 1e-12);
  planner.nan_end = false;
  // The goal at the vehicle: nothing to plan.
  const int before = planner.plans;
  EXPECT_FALSE(pilot.replan(2.0, depth, VehicleState{Vec3(1, 12, 3)}, R, Vec3(1, 12, 3)).has_value());
  EXPECT_EQ(planner.plans, before);
}

TEST(Pilot, ADelayedPlanIsFlownOnlyOnceItsCommandsArrive) {
  StepPlanner planner;
  Pilot pilot(planner, YawConfig{}, Vec3(0, 0, 3), 0.0);
  world::DepthImage depth;
  const Vec3 goal(100, 0, 3);
  ASSERT_TRUE(pilot.replan(1.0, depth, VehicleState{Vec3(0, 0, 3)}, Mat3::Identity(), goal).has_value());
  // The second plan starts 1 m aside at t = 1.5 and arrives 0.1 s later: until then the first is flown.
  ASSERT_TRUE(pilot.replan(1.5, depth, VehicleState{Vec3(0, 1, 3)}, Mat3::Identity(), goal, nullptr, 0.1).has_value());
  const double first_at_1_55 = pilot.reference(1.55).position.y();
  EXPECT_EQ(first_at_1_55, 0.0);
  EXPECT_EQ(pilot.latest(1.55).position.y(), 1.0);  // what the planning side asked for
  EXPECT_EQ(pilot.reference(1.6).position.y(), 1.0);  // arrived
  EXPECT_EQ(pilot.command(1.55, Vec3(0, 0, 3), goal, 0.02).position.y(), 0.0);
  EXPECT_EQ(pilot.command(1.6, Vec3(0, 0, 3), goal, 0.02).position.y(), 1.0);
  // Flown from its own start time: at 1.6 it is 0.1 s into its 1 s step of 2 m.
  const Vec3 expect = Vec3(0, 1, 3) + Quintic(State{}, State{Vec3(2, 0, 0), Vec3::Zero(), Vec3::Zero()}, 1.0).position(0.1);
  EXPECT_LT((pilot.reference(1.6).position - expect).norm(), 1e-12);
  // A plan without a delay arrives at once and overtakes every plan still on its way.
  ASSERT_TRUE(pilot.replan(2.0, depth, VehicleState{Vec3(0, 2, 3)}, Mat3::Identity(), goal, nullptr, 0.3).has_value());
  ASSERT_TRUE(pilot.replan(2.1, depth, VehicleState{Vec3(0, 3, 3)}, Mat3::Identity(), goal).has_value());
  EXPECT_EQ(pilot.reference(2.5).position.y(), 3.0);
  EXPECT_EQ(pilot.command(2.5, Vec3(0, 3, 3), goal, 0.02).position.y(), 3.0);
  EXPECT_NE(saga::testing::error_message([&] {
              pilot.replan(3.0, depth, VehicleState{Vec3(0, 3, 3)}, Mat3::Identity(), goal, nullptr, -0.1);
            }).find("command delay"),
            std::string::npos);
}

TEST(Pilot, CommandsTurnTheYawAsThePlanAsksWithinTheRateLimit) {
  StepPlanner planner;
  planner.look = -kPi / 2;  // look right
  YawConfig yc;
  Pilot pilot(planner, yc, Vec3::Zero(), 0.0);
  world::DepthImage depth;
  pilot.replan(0.0, depth, VehicleState{}, Mat3::Identity(), Vec3(20, 0, 0));
  const double dt = 0.02;
  const TrackingCommand c = pilot.command(0.0, Vec3::Zero(), Vec3(20, 0, 0), dt);
  EXPECT_NEAR(c.yaw_rad, -yc.rate_limit_rps * dt, 1e-15);
  EXPECT_EQ(pilot.yaw(), c.yaw_rad);
  EXPECT_EQ(c.position, pilot.reference(0.0).position);
}

}  // namespace
}  // namespace saga::plan
