// The classical planners' replan rules, one at a time (saga/plan/classical/replan_fsm.hpp), and
// the searches' cell key against brute force.
#include <gtest/gtest.h>

#include <set>

#include "saga/core/random.hpp"
#include "saga/plan/classical/options.hpp"
#include "saga/plan/classical/replan_fsm.hpp"
#include "saga/plan/search/cell_key.hpp"

namespace saga::plan {
namespace {

ReplanRules ego_like() {  // replan after 1.5 m, unless within 2 m of the goal
  ReplanRules r;
  r.replan_distance_m = 1.5;
  r.no_replan_goal_m = 2.0;
  r.emergency_s = 1.0;
  return r;
}

ReplanInputs flying_clear() {  // 0.5 s into a 3 s trajectory, 0.5 m flown, the goal 20 m away
  ReplanInputs in;
  in.flying = true;
  in.timed = true;
  in.tau_s = 0.5;
  in.duration_s = 3.0;
  in.goal_distance_m = 20.0;
  in.flown_m = 0.5;
  return in;
}

TEST(ReplanFsm, NothingFlownOrNoClockPlansANewTrajectory) {
  ReplanInputs in = flying_clear();
  EXPECT_EQ(decide_replan(ego_like(), in), ReplanState::kExecute);
  in.flying = false;
  EXPECT_EQ(decide_replan(ego_like(), in), ReplanState::kNewTrajectory);
  in = flying_clear();
  in.timed = false;
  EXPECT_EQ(decide_replan(ego_like(), in), ReplanState::kNewTrajectory);
  // Even with a collision ahead: there is no current trajectory to brake along.
  in.blocked_at_s = 0.6;
  EXPECT_EQ(decide_replan(ego_like(), in), ReplanState::kNewTrajectory);
}

TEST(ReplanFsm, ATrajectoryThatRanOutIsReplanned) {
  ReplanInputs in = flying_clear();
  in.tau_s = in.duration_s;
  EXPECT_EQ(decide_replan(ego_like(), in), ReplanState::kReplan);
  in.tau_s = in.duration_s + 1.0;
  in.goal_distance_m = 0.5;  // near the goal too: it ran out all the same
  EXPECT_EQ(decide_replan(ego_like(), in), ReplanState::kReplan);
}

TEST(ReplanFsm, ACollisionUnderTheEmergencyTimeBrakesAndFartherReplans) {
  const ReplanRules rules = ego_like();
  Rng rng(11);
  for (int k = 0; k < 200; ++k) {
    ReplanInputs in = flying_clear();
    in.tau_s = rng.uniform(0.0, 2.9);
    const double ahead = rng.uniform(0.0, 3.0);
    in.blocked_at_s = in.tau_s + ahead;
    in.goal_distance_m = rng.uniform(0.0, 30.0);  // the goal does not matter to a collision
    const ReplanState expected = ahead < rules.emergency_s ? ReplanState::kEmergency : ReplanState::kReplan;
    EXPECT_EQ(decide_replan(rules, in), expected) << "collision " << ahead << " s ahead";
  }
}

TEST(ReplanFsm, TheDistanceRuleReplansOnlyFarFromTheGoal) {
  const ReplanRules rules = ego_like();
  ReplanInputs in = flying_clear();
  in.flown_m = 1.4;
  EXPECT_EQ(decide_replan(rules, in), ReplanState::kExecute);
  in.flown_m = 1.6;
  EXPECT_EQ(decide_replan(rules, in), ReplanState::kReplan);
  in.goal_distance_m = 1.9;  // within no_replan_goal_m: keep flying to it
  EXPECT_EQ(decide_replan(rules, in), ReplanState::kExecute);
  in.goal_distance_m = 2.1;
  EXPECT_EQ(decide_replan(rules, in), ReplanState::kReplan);
  // Time on the trajectory is no rule of Ego-planner's.
  in = flying_clear();
  in.tau_s = 2.9;
  EXPECT_EQ(decide_replan(rules, in), ReplanState::kExecute);
}

TEST(ReplanFsm, TheIntervalRuleReplansAfterItsTime) {
  ReplanRules rules;  // Fast-planner's here: every 1 s
  rules.replan_interval_s = 1.0;
  ReplanInputs in = flying_clear();
  in.flown_m = 5.0;  // distance is no rule of this one
  in.tau_s = 0.9;
  EXPECT_EQ(decide_replan(rules, in), ReplanState::kExecute);
  in.tau_s = 1.1;
  EXPECT_EQ(decide_replan(rules, in), ReplanState::kReplan);
}

TEST(ReplanFsm, TheRulesOfEachPlannerComeFromItsOptions) {
  EgoOptions e;
  const ReplanRules re = replan_rules(e);
  EXPECT_EQ(re.replan_distance_m, e.replan_distance_m);
  EXPECT_EQ(re.replan_interval_s, 0.0);
  EXPECT_EQ(re.no_replan_goal_m, e.no_replan_goal_m);
  EXPECT_EQ(re.brake_acc_mps2, e.max_acc_mps2);
  FastOptions f;
  const ReplanRules rf = replan_rules(f);
  EXPECT_EQ(rf.replan_distance_m, 0.0);
  EXPECT_EQ(rf.replan_interval_s, f.replan_interval_s);
  EXPECT_EQ(rf.check_fraction, f.check_fraction);
  EXPECT_EQ(rf.brake_acc_mps2, f.max_acc_mps2);
  ReplanRules bad;
  bad.check_fraction = 0.0;
  EXPECT_THROW(bad.validate(), Error);
  EXPECT_STREQ(to_string(ReplanState::kEmergency), "emergency");
}

TEST(CellKey, DistinctForEveryCellOfABoxAroundTheOriginAndFarOut) {
  for (const int base : {0, -(1 << 19), (1 << 20) - 8}) {
    std::set<std::uint64_t> keys;
    int n = 0;
    for (int x = base - 4; x < base + 4; ++x)
      for (int y = -4; y < 4; ++y)
        for (int z = -4; z < 4; ++z, ++n) keys.insert(cell_key(mapping::Cell(x, y, z)));
    EXPECT_EQ(static_cast<int>(keys.size()), n) << "cells around x = " << base;
  }
}

}  // namespace
}  // namespace saga::plan
