#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/safety/depth_check.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/error_message.hpp"
#include "support/scenes.hpp"
#include "support/stub_planners.hpp"

namespace saga::plan {
namespace {

using testing::clear;
using testing::sampled_max;
using testing::Scene;
using testing::straight;
using testing::ScriptedPlanner;

TEST(DepthFrameCheck, ReachLimitsHowFarAlongThePathItMustBeClear) {
  // A pillar (radius 0.3) on the line ahead at 7 m: a straight 10 m path is blocked; clear when
  // only its samples out to 6 m need be (its surface, at 6.7 m, is 0.7 m beyond them); blocked
  // again at 6.5 m, where the samples come within the 0.5 m clearance of it.
  Scene s;
  s.pillar(7.0, 0.0, 0.3);
  const world::DepthImage d = s.depth();
  const DepthFrameCheck frame(d, s.camera);
  const Quintic q = straight(Vec3(10, 0, 0));
  EXPECT_FALSE(clear(frame.check(q, 0.5, 1.0)));
  EXPECT_TRUE(clear(frame.check(q, 0.5, 1.0, 6.0)));
  EXPECT_FALSE(clear(frame.check(q, 0.5, 1.0, 6.5)));
  EXPECT_TRUE(clear(check_path_in_depth(q, d, s.camera, 0.5, 1.0, 6.0)));
  // Through the checked planner: reach_m beyond the brake's stop. At 3 m/s with 2.67 m/s^2 the
  // brake stops in 3 * T / 2 - 2.67 T^2 / 12 with T the grid duration; 3 m beyond that is short
  // of the pillar, so the blocked path is flown rather than an escape.
  State now;
  now.velocity = Vec3(3, 0, 0);
  const MotionLimits lim{4.0, 2.67};
  const Quintic b = brake_trajectory(now, lim.max_accel_mps2);
  const double stop_m = b.position(b.duration()).norm();
  ASSERT_LT(stop_m + 1.0, 6.2);
  PlanRequest r;
  r.depth = &d;
  r.velocity_body = now.velocity;
  r.goal_body = Vec3(20, 0, 0);
  CheckOptions near;
  near.reach_m = 6.2 - 0.5 - stop_m;  // the samples stop 0.5 m short of the surface
  CheckOptions whole;
  ASSERT_EQ(whole.reach_m, 0.0);  // the default: the whole path
  const std::vector<std::pair<Vec3, double>> ahead{{Vec3(10, 0, 0), 1.0}};
  EXPECT_EQ(CheckedPlanner(std::make_unique<ScriptedPlanner>(ahead), near, s.camera, lim).plan(r).best().anchor, 0);
  EXPECT_NE(CheckedPlanner(std::make_unique<ScriptedPlanner>(ahead), whole, s.camera, lim).plan(r).best().anchor, 0);
}

TEST(CheckedPlanner, TakesTheBestScoredClearCandidateThenAnEscapeThenTheBrake) {
  Scene s;
  s.pillar(3.8, 0.0, 0.4);  // on the straight line ahead, nearer than the straight escape reaches
  const world::DepthImage d = s.depth();
  const MotionLimits lim{4.0, 2.67};
  PlanRequest r;
  r.depth = &d;
  r.velocity_body = Vec3(3, 0, 0);
  r.goal_body = Vec3(20, 0, 0);
  // The best score goes through the pillar, the second and third pass 1.5 m and more beside it.
  const std::vector<std::pair<Vec3, double>> ends{{Vec3(8, 0, 0), 1.0}, {Vec3(8, -4, 0), 3.0}, {Vec3(8, 4, 0), 2.0}};
  CheckedPlanner checked(std::make_unique<ScriptedPlanner>(ends), CheckOptions{}, s.camera, lim);
  EXPECT_EQ(checked.name(), "scripted+check");
  PlanResult res = checked.plan(r);
  EXPECT_EQ(res.best().anchor, 2);
  EXPECT_EQ(res.candidates.size(), 3u);
  EXPECT_GE(res.latency_ms, 0.0);

  // Only the blocked one: an escape, to a stop 2 m beyond the brake's, clear in the frame. (Each
  // brake below looks towards its own frame's open side: keep_turning off.)
  CheckOptions per_frame;
  per_frame.keep_turning = false;
  CheckedPlanner escaping(std::make_unique<ScriptedPlanner>(std::vector<std::pair<Vec3, double>>{ends[0]}),
                          per_frame, s.camera, lim);
  res = escaping.plan(r);
  ASSERT_EQ(res.best().source, PlanSource::kEscape);
  const Quintic& e = res.best().trajectory.quintic();
  State now;
  now.velocity = r.velocity_body;
  const Quintic b = brake_trajectory(now, lim.max_accel_mps2);
  EXPECT_NEAR(e.position(e.duration()).norm(), CheckOptions{}.escape_m + b.position(b.duration()).norm(), 1e-9);
  EXPECT_GT(std::abs(e.position(e.duration()).y()), 0.5);  // aside, not through the pillar
  EXPECT_LT(e.velocity(e.duration()).norm(), 1e-9);
  EXPECT_LE(e.max_acceleration(), lim.max_accel_mps2 + 1e-9);
  EXPECT_TRUE(clear(check_path_in_depth(e, d, s.camera, 0.5, 1.0)));

  // A wall ahead leaves no escape: the brake, at rest straight ahead.
  Scene walled;
  for (double y = -8; y <= 8; y += 0.3) walled.pillar(2.6, y, 0.2);
  const world::DepthImage dw = walled.depth();
  r.depth = &dw;
  res = escaping.plan(r);
  ASSERT_EQ(res.best().source, PlanSource::kBrake);
  EXPECT_LT(res.best().trajectory.velocity(res.best().trajectory.duration()).norm(), 1e-9);
  EXPECT_NEAR(res.best().trajectory.position(res.best().trajectory.duration()).y(), 0.0, 1e-9);
  // Braking, it asks to look look_deg towards the more open half: the wall ends 1.5 m left of
  // the middle here, so the left half sees farther.
  Scene open_left;
  for (double y = -8; y <= -1.5; y += 0.3) open_left.pillar(2.6, y, 0.2);
  for (double y = -1.5; y <= 1.5; y += 0.3) open_left.pillar(2.6, y, 0.2);
  for (double y = 1.5; y <= 8; y += 0.3) open_left.pillar(6.0, y, 0.2);
  const world::DepthImage dl = open_left.depth();
  EXPECT_NEAR(res.look_yaw_rad, deg2rad(CheckOptions{}.look_deg) * open_side(dw, dw.height / 6, 20.0), 1e-12);
  r.depth = &dl;
  res = escaping.plan(r);
  ASSERT_EQ(res.best().source, PlanSource::kBrake);
  EXPECT_NEAR(res.look_yaw_rad, deg2rad(60.0), 1e-12);
  Scene open_right = open_left;
  for (auto& o : open_right.spec.obstacles) {
    auto& c = std::get<world::Cylinder>(o);
    c.base.y() = -c.base.y(), c.top.y() = -c.top.y();
  }
  const world::DepthImage dr = open_right.depth();
  r.depth = &dr;
  res = escaping.plan(r);
  ASSERT_EQ(res.best().source, PlanSource::kBrake);
  EXPECT_NEAR(res.look_yaw_rad, -deg2rad(60.0), 1e-12);
  // Not when something is clear, nor with look_deg 0.
  r.depth = &d;
  EXPECT_TRUE(std::isnan(checked.plan(r).look_yaw_rad));
  CheckOptions no_look;
  no_look.look_deg = 0;
  CheckedPlanner still(std::make_unique<ScriptedPlanner>(std::vector<std::pair<Vec3, double>>{ends[0]}), no_look,
                       s.camera, lim);
  r.depth = &dl;
  res = still.plan(r);
  EXPECT_EQ(res.best().source, PlanSource::kBrake);
  EXPECT_TRUE(std::isnan(res.look_yaw_rad));
  r.depth = &dw;

  // Without escape and brake, the base's choice stands.
  CheckOptions plain;
  plain.escape_m = 0;
  plain.brake = false;
  CheckedPlanner as_is(std::make_unique<ScriptedPlanner>(std::vector<std::pair<Vec3, double>>{ends[0]}), plain,
                       s.camera, lim);
  EXPECT_EQ(as_is.plan(r).best().anchor, 0);

  // A frame of the wrong size names both sizes.
  world::DepthImage small;
  small.width = 80;
  small.height = 45;
  small.depth.assign(80 * 45, 0.0f);
  r.depth = &small;
  try {
    checked.plan(r);
    ADD_FAILURE() << "no error for a wrong-sized frame";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("80x45"), std::string::npos) << err.what();
  }
}

// A wall 2.6 m ahead that, on `side` (+1 left, -1 right) beyond 1.5 m from the middle, stands
// back to 6 m: that half of the frame sees farther.
Scene wall_open_to(int side) {
  Scene s;
  for (double y = -8; y <= 1.5; y += 0.3) s.pillar(2.6, side * y, 0.2);
  for (double y = 1.5; y <= 8; y += 0.3) s.pillar(6.0, side * y, 0.2);
  return s;
}

TEST(CheckedPlanner, KeepsTurningTheWayItBeganWhileItBrakes) {
  const world::DepthImage left = wall_open_to(1).depth(), right = wall_open_to(-1).depth();
  Scene open;
  const world::DepthImage clear = open.depth();
  ASSERT_EQ(open_side(left, left.height / 6, 20.0), 1);
  ASSERT_EQ(open_side(right, right.height / 6, 20.0), -1);
  const MotionLimits lim{4.0, 2.67};
  PlanRequest r;
  r.velocity_body = Vec3(3, 0, 0);
  r.goal_body = Vec3(20, 0, 0);
  const auto look = [&r](CheckedPlanner& p, const world::DepthImage& d) {
    r.depth = &d;
    const PlanResult res = p.plan(r);
    return std::isnan(res.look_yaw_rad) ? 0.0 : res.look_yaw_rad / deg2rad(60);
  };
  const std::vector<std::pair<Vec3, double>> ahead{{Vec3(8, 0, 0), 1.0}};
  for (bool keep : {false, true}) {
    CheckOptions o;
    o.keep_turning = keep;
    CheckedPlanner p(std::make_unique<ScriptedPlanner>(ahead), o, open.camera, lim);
    EXPECT_DOUBLE_EQ(look(p, left), 1.0);
    EXPECT_DOUBLE_EQ(look(p, right), keep ? 1.0 : -1.0) << keep;  // still braking
    EXPECT_DOUBLE_EQ(look(p, clear), 0.0);                          // a path: the turn is over
    EXPECT_DOUBLE_EQ(look(p, right), -1.0);
    EXPECT_DOUBLE_EQ(look(p, left), keep ? -1.0 : 1.0) << keep;
    p.reset();
    EXPECT_DOUBLE_EQ(look(p, left), 1.0);
  }
}

TEST(CheckedPlanner, RemembersWhatEarlierFramesSawBesideThePath) {
  // A pillar (r 0.15) that the first frame sees 2.4 m ahead. 2 m on it is out of the frame (its
  // edge about 48 deg from the axis), 0.48 m from the vehicle, and the best-scored candidate,
  // bearing 10.6 deg right, passes it at 0.34 m in its first metre, which the frame exempts.
  Scene s;
  s.pillar(2.3, -0.55, 0.15);
  const world::DepthImage before = s.depth();
  Scene on = s;
  on.pose.position = Vec3(2.0, 0, 1.5);
  const world::DepthImage now = on.depth();
  const MotionLimits lim{4.0, 2.67};
  const std::vector<std::pair<Vec3, double>> ends{{Vec3(8, -1.5, 0), 1.0}, {Vec3(8, 4, 0), 2.0}};
  PlanRequest first, second;
  first.depth = &before;
  first.velocity_body = second.velocity_body = Vec3(3, 0, 0);
  first.goal_body = second.goal_body = Vec3(20, 0, 0);
  first.position_world = s.pose.position;
  second.depth = &now;
  second.position_world = on.pose.position;
  ASSERT_TRUE(clear(check_path_in_depth(straight(ends[0].first), now, s.camera, 0.5, 1.0)));  // the frame alone
  ASSERT_FALSE(clear(check_path_in_depth(straight(ends[0].first), before, s.camera, 0.5, 1.0)));
  for (int frames : {0, 1, 2, 30}) {
    CheckOptions o;
    o.memory_frames = frames;
    CheckedPlanner checked(std::make_unique<ScriptedPlanner>(ends), o, s.camera, lim);
    EXPECT_EQ(checked.plan(first).best().anchor, 1);  // the first frame shows the pillar on the path
    // Remembering the frame before (2 or more), it takes the left candidate.
    EXPECT_EQ(checked.plan(second).best().anchor, frames >= 2 ? 1 : 0) << frames;
    checked.reset();  // a new flight: forgotten
    EXPECT_EQ(checked.plan(second).best().anchor, 0) << frames;
  }
  CheckOptions bad;
  bad.memory_frames = -1;
  EXPECT_THROW(bad.validate(), Error);
  PlanRequest lost = second;
  lost.position_world.x() = std::numeric_limits<double>::quiet_NaN();
  CheckedPlanner checked(std::make_unique<ScriptedPlanner>(ends), CheckOptions{}, s.camera, lim);
  EXPECT_NE(saga::testing::error_message([&] { checked.plan(lost); }).find("position_world"), std::string::npos);
}

TEST(CheckedPlanner, KeepsFlyingItsLastPathWhileNoCandidateIsClearAndItIs) {
  // One candidate, 8 m straight ahead at 3 m/s (T = 8/3 s). A pillar (r 0.3) at world x = 9.3:
  // from x = 0 the candidate ends 1 m short of it (clear); from x = 1.5 (t = 0.5 s along it) the
  // same candidate runs into it, while the rest of the first one still ends 1 m short.
  const MotionLimits lim{4.0, 2.67};
  const std::vector<std::pair<Vec3, double>> ends{{Vec3(8, 0, 0), 1.0}};
  const auto frame_at = [](double x) {
    Scene s;
    s.pillar(9.3, 0.0, 0.3);
    s.pose.position = Vec3(x, 0, 1.5);
    return s.depth();
  };
  const world::DepthImage d0 = frame_at(0.0), d1 = frame_at(1.5), d2 = frame_at(3.0), d3 = frame_at(6.3);
  const auto request = [](const world::DepthImage& d, double x, double t) {
    PlanRequest r;
    r.depth = &d;
    r.velocity_body = Vec3(3, 0, 0);
    r.goal_body = Vec3(30, 0, 0);
    r.position_world = Vec3(x, 0, 1.5);
    r.time_s = t;
    return r;
  };
  const Scene camera_only;
  const auto planner = [&](const CheckOptions& o) {
    return CheckedPlanner(std::make_unique<ScriptedPlanner>(ends), o, camera_only.camera, lim);
  };
  ASSERT_FALSE(clear(check_path_in_depth(straight(ends[0].first), d1, camera_only.camera, 0.5, 1.0)));

  CheckOptions keep;
  keep.keep_previous = true;
  CheckedPlanner checked = planner(keep);
  ASSERT_EQ(checked.plan(request(d0, 0.0, 0.0)).best().anchor, 0);
  PlanResult res = checked.plan(request(d1, 1.5, 0.5));
  ASSERT_EQ(res.best().source, PlanSource::kKeep);
  EXPECT_STREQ(to_string(res.best().source), "keep");
  EXPECT_EQ(res.best().anchor, -1);
  EXPECT_STREQ(to_string(PlanSource::kLattice), "lattice");
  EXPECT_STREQ(to_string(PlanSource::kEscape), "escape");
  EXPECT_EQ(checked.state(), CheckState::kKeep);
  EXPECT_STREQ(to_string(checked.state()), "keep");
  EXPECT_TRUE(std::isnan(res.look_yaw_rad));
  // The rest of the first path in the new body frame: 3 t for t in [0, 8/3 - 0.5], as it was.
  const Quintic& rest = res.best().trajectory.quintic();
  EXPECT_NEAR(rest.duration(), 8.0 / 3.0 - 0.5, 1e-12);
  for (int k = 0; k <= 20; ++k) {
    const double t = rest.duration() * k / 20;
    EXPECT_LT((rest.position(t) - Vec3(3 * t, 0, 0)).norm(), 1e-9) << t;
    EXPECT_LT((rest.velocity(t) - Vec3(3, 0, 0)).norm(), 1e-9) << t;
  }
  // Again a frame on: still the first path, not the rest of the rest.
  res = checked.plan(request(d2, 3.0, 1.0));
  ASSERT_EQ(res.best().source, PlanSource::kKeep);
  EXPECT_NEAR(res.best().trajectory.duration(), 8.0 / 3.0 - 1.0, 1e-12);
  EXPECT_LT((res.best().trajectory.position(res.best().trajectory.duration()) - Vec3(5, 0, 0)).norm(), 1e-9);
  // Its end nearer than an escape's (t = 2.1 s: 1.7 m left; the brake stops in 1.7 m, the escape
  // 2 m beyond): not kept.
  EXPECT_NE(checked.plan(request(d3, 6.3, 2.1)).best().source, PlanSource::kKeep);

  // Not kept: with the option off, the default (an escape instead), without a time, off the path (0.3 m
  // aside, or 0.5 m/s slower), or when its rest is blocked too.
  const auto second_frame = [&](const CheckOptions& o, PlanRequest r) {
    CheckedPlanner c = planner(o);
    EXPECT_EQ(c.plan(request(d0, 0.0, 0.0)).best().anchor, 0);
    return c.plan(r).best().source;
  };
  EXPECT_FALSE(CheckOptions{}.keep_previous);  // the default
  EXPECT_EQ(second_frame(CheckOptions{}, request(d1, 1.5, 0.5)), PlanSource::kEscape);
  PlanRequest untimed = request(d1, 1.5, 0.5);
  untimed.time_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(second_frame(keep, untimed), PlanSource::kEscape);
  PlanRequest aside = request(d1, 1.5, 0.5);
  aside.position_world.y() = 0.3;
  EXPECT_NE(second_frame(keep, aside), PlanSource::kKeep);
  PlanRequest slower = request(d1, 1.5, 0.5);
  slower.velocity_body.x() = 2.5;
  EXPECT_NE(second_frame(keep, slower), PlanSource::kKeep);
  Scene nearer;
  nearer.pillar(8.3, 0.0, 0.3);  // the rest ends 0.2 m from it
  nearer.pose.position = Vec3(1.5, 0, 1.5);
  const world::DepthImage dn = nearer.depth();
  EXPECT_NE(second_frame(keep, request(dn, 1.5, 0.5)), PlanSource::kKeep);
  // A brake, or a new flight, forgets the path.
  CheckedPlanner forgetting = planner(keep);
  ASSERT_EQ(forgetting.plan(request(d0, 0.0, 0.0)).best().anchor, 0);
  forgetting.reset();
  EXPECT_EQ(forgetting.plan(request(d1, 1.5, 0.5)).best().source, PlanSource::kEscape);
  Scene walled;  // a wall 2.6 m ahead of the vehicle 0.1 s along the path
  for (double y = -8; y <= 8; y += 0.3) walled.pillar(2.9, y, 0.2);
  walled.pose.position = Vec3(0.3, 0, 1.5);
  const world::DepthImage dw = walled.depth();
  CheckedPlanner braking = planner(keep);
  ASSERT_EQ(braking.plan(request(d0, 0.0, 0.0)).best().anchor, 0);
  ASSERT_EQ(braking.plan(request(dw, 0.3, 0.1)).best().source, PlanSource::kBrake);  // the rest is walled off too
  EXPECT_NE(braking.plan(request(d1, 1.5, 0.5)).best().source, PlanSource::kKeep);
}

TEST(CheckOptions, ConfigReaderChecksItsFields) {
  EXPECT_EQ(read_check_options(Config()).enabled, CheckOptions{}.enabled);
  const Config c = Config::from_string("check: {enabled: false, clearance_m: 0.4, escape_m: 0}", "t.yaml");
  EXPECT_FALSE(read_check_options(c).enabled);
  EXPECT_EQ(read_check_options(c).clearance_m, 0.4);
  const auto message = [](const std::string& yaml) {
    return saga::testing::error_message([&] { read_check_options(Config::from_string(yaml, "t.yaml")); });
  };
  EXPECT_NE(message("check: {clearance_m: -1}").find("check.clearance_m"), std::string::npos);
  EXPECT_NE(message("check: {escape_m: .inf}").find("check.escape_m"), std::string::npos);
  EXPECT_NE(message("check: {look_deg: 200}").find("check.look_deg"), std::string::npos);
  EXPECT_NE(message("check: {reach_m: -1}").find("check.reach_m"), std::string::npos);
  EXPECT_NE(message("check: {memory_frames: -2}").find("check.memory_frames"), std::string::npos);
  EXPECT_EQ(read_check_options(Config::from_string("check: {look_deg: 0}", "t.yaml")).look_deg, 0.0);
  EXPECT_TRUE(read_check_options(Config::from_string("check: {keep_previous: true}", "t.yaml")).keep_previous);
  EXPECT_NE(message("check: {clear: 1}").find("unknown key 'clear'"), std::string::npos);
}

}  // namespace
}  // namespace saga::plan
