// RecordingPlanner: every n-th request kept as it was asked, the base's answer passed on.
#include <gtest/gtest.h>

#include "saga/core/error.hpp"
#include "saga/sim/recorder.hpp"
#include "test_planners.hpp"

namespace saga::sim {
namespace {

TEST(RecordingPlanner, KeepsEveryNthRequestAndPassesTheAnswerOn) {
  std::vector<PlannedState> kept;
  RecordingPlanner rec(std::make_unique<testing::GoalPlanner>(2.0), 3, &kept);
  EXPECT_EQ(rec.name(), "goal");
  world::DepthImage depth;
  depth.width = 2;
  depth.height = 1;
  depth.depth = {1.5f, world::DepthImage::kNoHit};
  testing::GoalPlanner reference(2.0);
  for (int i = 0; i < 7; ++i) {
    plan::PlanRequest r;
    r.depth = &depth;
    r.velocity_body = Vec3(i, 0, 0);
    r.goal_body = Vec3(10, i, 0);
    r.position_world = Vec3(0, 0, i);
    r.time_s = 0.1 * i;
    const plan::PlanResult got = rec.plan(r), want = reference.plan(r);
    ASSERT_EQ(got.chosen, want.chosen);
    EXPECT_EQ(got.best().terminal_body.position, want.best().terminal_body.position);
  }
  ASSERT_EQ(kept.size(), 3u);  // requests 0, 3, 6
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(kept[static_cast<size_t>(k)].velocity_body.x(), 3 * k);
    EXPECT_EQ(kept[static_cast<size_t>(k)].goal_body.y(), 3 * k);
    EXPECT_EQ(kept[static_cast<size_t>(k)].position_world.z(), 3 * k);
    EXPECT_DOUBLE_EQ(kept[static_cast<size_t>(k)].time_s, 0.3 * k);
    EXPECT_EQ(kept[static_cast<size_t>(k)].depth.depth, depth.depth);
  }
  // A new flight counts from its first request again.
  rec.reset();
  plan::PlanRequest r;
  r.depth = &depth;
  rec.plan(r);
  EXPECT_EQ(kept.size(), 4u);
  EXPECT_THROW(RecordingPlanner(nullptr, 1, &kept), Error);
  EXPECT_THROW(RecordingPlanner(std::make_unique<testing::GoalPlanner>(2.0), 0, &kept), Error);
  EXPECT_THROW(RecordingPlanner(std::make_unique<testing::GoalPlanner>(2.0), 1, nullptr), Error);
}

}  // namespace
}  // namespace saga::sim
