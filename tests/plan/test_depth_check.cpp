#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/depth_check.hpp"
#include "saga/world/geometric_world.hpp"
#include "scenes.hpp"
#include "support/error_message.hpp"

namespace saga::plan {
namespace {

using testing::sampled_max;
using testing::Scene;

TEST(Brake, StraightStopMatchesTheClosedForm) {
  // From v0, decelerating at A from t = 0 to rest with zero acceleration: the speed is the cubic
  // v0 (1 - x s + (2x - 3) s^2 + (2 - x) s^3), s = t / T, x = A T / v0, whose deceleration stays
  // within A exactly when x >= 3/2; the stop lies v0 T / 2 - A T^2 / 12 ahead (0.5625 v0^2 / A at
  // the shortest T, against 0.5 for a constant deceleration). Near rest A is |v0| / 0.25 s.
  for (double v0 : {0.3, 2.0, 4.0})
    for (double a_max : {0.67, 2.67, 6.0}) {
      State s;
      s.velocity = Vec3(v0, 0, 0);
      s.acceleration = Vec3(0.5, 0.2, 0);  // replaced by the brake's own
      const Quintic q = brake_trajectory(s, a_max);
      const double A = std::min(a_max, v0 / 0.25);
      const double T_exact = 1.5 * v0 / A;
      EXPECT_GE(q.duration(), T_exact - 1e-9) << v0 << " " << a_max;
      EXPECT_LT(q.duration(), T_exact + 0.05 + 1e-9) << v0 << " " << a_max;
      const double T = q.duration();
      EXPECT_NEAR(q.position(T).x(), v0 * T / 2 - A * T * T / 12, 1e-9);
      EXPECT_NEAR(q.acceleration(0).x(), -A, 1e-9);
      EXPECT_NEAR(q.acceleration(0).y(), 0.0, 1e-12);
      for (int k = 0; k <= 100; ++k) EXPECT_GE(q.velocity(T * k / 100).x(), -1e-9);  // never backwards
    }
}

TEST(Brake, EndsAtRestWithinTheLimitAndNoGridDurationIsShorter) {
  Rng rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    State s;
    s.velocity = Vec3(rng.uniform(0, 4), rng.uniform(-1.5, 1.5), rng.uniform(-0.5, 0.5));
    s.acceleration = Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-0.5, 0.5));
    const double a_max = std::min(2.67, s.velocity.norm() / 0.25);  // A
    const Quintic q = brake_trajectory(s, 2.67);
    const State end = q.state(q.duration());
    EXPECT_LT(end.velocity.norm(), 1e-9);
    EXPECT_LT(end.acceleration.norm(), 1e-9);
    EXPECT_LT((q.state(0).velocity - s.velocity).norm(), 1e-12);
    EXPECT_LE(sampled_max(q, true), a_max * (1 + 1e-6)) << trial;
    // The same stop one grid step shorter breaks the limit.
    State from = q.state(0);
    const double T = q.duration() - 0.05;
    if (T > 1e-6) {
      State stop;
      stop.position = from.velocity * (T / 2) + from.acceleration * (T * T / 12);
      EXPECT_GT(sampled_max(Quintic(from, stop, T), true), a_max * (1 + 1e-6)) << trial;
    }
  }
  EXPECT_THROW(brake_trajectory(State{}, 0.0), Error);
  State bad;
  bad.velocity.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(brake_trajectory(bad, 2.0), Error);
}

Quintic straight(const Vec3& end, double speed = 3.0) {
  State s, e;
  s.velocity = speed * end.normalized();
  e.position = end;
  e.velocity = speed * end.normalized();
  return Quintic(s, e, end.norm() / speed);
}

TEST(DepthFrameCheck, OneFrameForManyPathsAgreesWithTheSingleCheck) {
  Rng rng(21);
  for (int scene = 0; scene < 30; ++scene) {
    Scene s;
    for (int k = 0; k < 6; ++k) s.pillar(rng.uniform(2, 12), rng.uniform(-6, 6), rng.uniform(0.15, 0.5));
    const world::DepthImage d = s.depth();
    const DepthFrameCheck frame(d, s.camera);
    for (int k = 0; k < 10; ++k) {
      const Quintic q = straight(Vec3(rng.uniform(2, 10), rng.uniform(-5, 5), rng.uniform(-0.8, 0.8)));
      EXPECT_EQ(frame.path_clear(q, 0.5, 1.0), path_clear_in_depth(q, d, s.camera, 0.5, 1.0));
    }
  }
}

// Candidates scored as given, chosen by their lowest score.
class ScriptedPlanner final : public Planner {
 public:
  explicit ScriptedPlanner(std::vector<std::pair<Vec3, double>> ends) : ends_(std::move(ends)) {}
  PlanResult plan(const PlanRequest& r) override {
    if (r.depth == nullptr) throw error("scripted planner: no depth image");
    PlanResult res;
    for (size_t i = 0; i < ends_.size(); ++i) {
      Candidate c;
      c.anchor = static_cast<int>(i);
      c.trajectory = straight(ends_[i].first);
      c.score = ends_[i].second;
      res.candidates.push_back(c);
      if (res.chosen < 0 || c.score < res.candidates[static_cast<size_t>(res.chosen)].score) res.chosen = static_cast<int>(i);
    }
    return res;
  }
  std::string name() const override { return "scripted"; }

 private:
  std::vector<std::pair<Vec3, double>> ends_;
};

TEST(DepthFrameCheck, ReachLimitsHowFarAlongThePathItMustBeClear) {
  // A pillar (radius 0.3) on the line ahead at 7 m: a straight 10 m path is blocked; clear when
  // only its samples out to 6 m need be (its surface, at 6.7 m, is 0.7 m beyond them); blocked
  // again at 6.5 m, where the samples come within the 0.5 m clearance of it.
  Scene s;
  s.pillar(7.0, 0.0, 0.3);
  const world::DepthImage d = s.depth();
  const DepthFrameCheck frame(d, s.camera);
  const Quintic q = straight(Vec3(10, 0, 0));
  EXPECT_FALSE(frame.path_clear(q, 0.5, 1.0));
  EXPECT_TRUE(frame.path_clear(q, 0.5, 1.0, 6.0));
  EXPECT_FALSE(frame.path_clear(q, 0.5, 1.0, 6.5));
  EXPECT_TRUE(path_clear_in_depth(q, d, s.camera, 0.5, 1.0, 6.0));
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
  ASSERT_EQ(res.best().anchor, kEscapeAnchor);
  const Quintic& e = res.best().trajectory;
  State now;
  now.velocity = r.velocity_body;
  const Quintic b = brake_trajectory(now, lim.max_accel_mps2);
  EXPECT_NEAR(e.position(e.duration()).norm(), CheckOptions{}.escape_m + b.position(b.duration()).norm(), 1e-9);
  EXPECT_GT(std::abs(e.position(e.duration()).y()), 0.5);  // aside, not through the pillar
  EXPECT_LT(e.velocity(e.duration()).norm(), 1e-9);
  EXPECT_LE(e.max_acceleration(), lim.max_accel_mps2 + 1e-9);
  EXPECT_TRUE(path_clear_in_depth(e, d, s.camera, 0.5, 1.0));

  // A wall ahead leaves no escape: the brake, at rest straight ahead.
  Scene walled;
  for (double y = -8; y <= 8; y += 0.3) walled.pillar(2.6, y, 0.2);
  const world::DepthImage dw = walled.depth();
  r.depth = &dw;
  res = escaping.plan(r);
  ASSERT_EQ(res.best().anchor, kBrakeAnchor);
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
  ASSERT_EQ(res.best().anchor, kBrakeAnchor);
  EXPECT_NEAR(res.look_yaw_rad, deg2rad(60.0), 1e-12);
  Scene open_right = open_left;
  for (auto& o : open_right.spec.obstacles) {
    auto& c = std::get<world::Cylinder>(o);
    c.base.y() = -c.base.y(), c.top.y() = -c.top.y();
  }
  const world::DepthImage dr = open_right.depth();
  r.depth = &dr;
  res = escaping.plan(r);
  ASSERT_EQ(res.best().anchor, kBrakeAnchor);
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
  EXPECT_EQ(res.best().anchor, kBrakeAnchor);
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

TEST(NearField, HoldsAPathsFirstMetresToTheClearanceOrToNoCloserThanNow) {
  // A thin pole of points, vertical through (0, y0), from z = -1 to 1 every 0.05 m: a point's
  // distance to the nearest is at most 0.025 m more than to the pole's axis.
  const auto pole = [](double x0, double y0) {
    std::vector<Vec3> p;
    for (int k = -20; k <= 20; ++k) p.emplace_back(x0, y0, 0.05 * k);
    return NearField(p);
  };
  Rng rng(3);
  const NearField right = pole(0.0, -0.8);
  for (int k = 0; k < 50; ++k) {
    const Vec3 p(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-0.9, 0.9));
    const double axis = std::hypot(p.x(), p.y() + 0.8);
    EXPECT_GE(right.distance(p), axis - 1e-12);
    EXPECT_LE(right.distance(p), std::hypot(axis, 0.025) + 1e-12);
  }
  EXPECT_EQ(NearField({}).distance(Vec3::Zero()), std::numeric_limits<double>::infinity());
  // 0.8 m to the right: ahead is clear, towards it is not (within the first metre).
  EXPECT_TRUE(right.path_clear(straight(Vec3(10, 0, 0)), 0.5, 1.0));
  EXPECT_FALSE(right.path_clear(straight(Vec3(0.6, -3, 0)), 0.5, 1.0));
  EXPECT_TRUE(right.path_clear(straight(Vec3(0.6, -3, 0)), 0.5, 0.0));  // nothing exempt, nothing held
  EXPECT_TRUE(NearField({}).path_clear(straight(Vec3(0.6, -3, 0)), 0.5, 1.0));
  // Beyond the first metre it is the frame's business: a pole 2 m ahead on the path.
  EXPECT_TRUE(pole(2.0, 0.0).path_clear(straight(Vec3(10, 0, 0)), 0.5, 1.0));
  EXPECT_FALSE(pole(1.3, 0.0).path_clear(straight(Vec3(10, 0, 0)), 0.5, 1.0));
  // Already 0.3 m from a pole, inside the clearance: away and along are fine, closer is not
  // (straight towards (3, -3) passes 0.21 m from it).
  const NearField close = pole(0.0, -0.3);
  EXPECT_TRUE(close.path_clear(straight(Vec3(0, 3, 0)), 0.5, 1.0));
  EXPECT_TRUE(close.path_clear(straight(Vec3(10, 0, 0)), 0.5, 1.0));
  EXPECT_FALSE(close.path_clear(straight(Vec3(3, -3, 0)), 0.5, 1.0));
  EXPECT_FALSE(close.path_clear(straight(Vec3(0, -3, 0)), 0.5, 1.0));
}

TEST(SurfacePoints, EveryPointOnASurfaceWithinTheRadiusOnePerVoxel) {
  Rng rng(8);
  for (int scene = 0; scene < 8; ++scene) {
    Scene s;
    s.camera.pitch_deg = scene % 2 ? 10.0 : 0.0;  // the extrinsic pitch, as the check's frame has it
    for (int k = 0; k < 8; ++k) s.pillar(rng.uniform(1.5, 9), rng.uniform(-5, 5), rng.uniform(0.15, 0.5));
    const world::DepthImage d = s.depth();
    const world::GeometricWorld w(s.spec);
    int hits = 0;
    for (float v : d.depth) hits += world::DepthImage::is_hit(v);
    // A voxel too small to merge anything: one point per hit (of every second pixel and row).
    EXPECT_EQ(surface_points(d, s.camera, 1e9, 1e-6).size(), static_cast<size_t>(hits));
    int even = 0;
    for (int v = 0; v < d.height; v += 2)
      for (int u = 0; u < d.width; u += 2) even += world::DepthImage::is_hit(d.at(u, v));
    EXPECT_EQ(surface_points(d, s.camera, 1e9, 1e-6, 2).size(), static_cast<size_t>(even));
    const std::vector<Vec3> points = surface_points(d, s.camera, 4.0, 0.1);
    ASSERT_FALSE(points.empty());
    std::set<std::array<long, 3>> voxels;
    for (const Vec3& p : points) {
      EXPECT_LE(p.norm(), 4.0 + 1e-9);
      // Body frame: the scene's camera pose is the vehicle, unrotated.
      EXPECT_LT(std::abs(w.distance(s.pose.position + p)), 2e-3) << p.transpose();
      voxels.insert({std::lround(std::floor(p.x() / 0.1)), std::lround(std::floor(p.y() / 0.1)),
                     std::lround(std::floor(p.z() / 0.1))});
    }
    EXPECT_EQ(voxels.size(), points.size());  // no two in one voxel
  }
  Scene s;
  world::DepthImage small = s.depth();
  small.width = 80;
  EXPECT_NE(saga::testing::error_message([&] { surface_points(small, s.camera, 4.0, 0.1); }).find("80x"),
            std::string::npos);
  EXPECT_THROW(surface_points(s.depth(), s.camera, 4.0, 0.0), Error);
  EXPECT_THROW(surface_points(s.depth(), s.camera, 4.0, 0.1, 0), Error);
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
  ASSERT_TRUE(path_clear_in_depth(straight(ends[0].first), now, s.camera, 0.5, 1.0));  // the frame alone
  ASSERT_FALSE(path_clear_in_depth(straight(ends[0].first), before, s.camera, 0.5, 1.0));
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
  ASSERT_FALSE(path_clear_in_depth(straight(ends[0].first), d1, camera_only.camera, 0.5, 1.0));

  CheckOptions keep;
  keep.keep_previous = true;
  CheckedPlanner checked = planner(keep);
  ASSERT_EQ(checked.plan(request(d0, 0.0, 0.0)).best().anchor, 0);
  PlanResult res = checked.plan(request(d1, 1.5, 0.5));
  ASSERT_EQ(res.best().anchor, kKeepAnchor);
  EXPECT_STREQ(anchor_kind(res.best().anchor), "keep");
  EXPECT_STREQ(anchor_kind(0), "candidate");
  EXPECT_STREQ(anchor_kind(kEscapeAnchor), "escape");
  EXPECT_TRUE(std::isnan(res.look_yaw_rad));
  // The rest of the first path in the new body frame: 3 t for t in [0, 8/3 - 0.5], as it was.
  const Quintic& rest = res.best().trajectory;
  EXPECT_NEAR(rest.duration(), 8.0 / 3.0 - 0.5, 1e-12);
  for (int k = 0; k <= 20; ++k) {
    const double t = rest.duration() * k / 20;
    EXPECT_LT((rest.position(t) - Vec3(3 * t, 0, 0)).norm(), 1e-9) << t;
    EXPECT_LT((rest.velocity(t) - Vec3(3, 0, 0)).norm(), 1e-9) << t;
  }
  // Again a frame on: still the first path, not the rest of the rest.
  res = checked.plan(request(d2, 3.0, 1.0));
  ASSERT_EQ(res.best().anchor, kKeepAnchor);
  EXPECT_NEAR(res.best().trajectory.duration(), 8.0 / 3.0 - 1.0, 1e-12);
  EXPECT_LT((res.best().trajectory.position(res.best().trajectory.duration()) - Vec3(5, 0, 0)).norm(), 1e-9);
  // Its end nearer than an escape's (t = 2.1 s: 1.7 m left; the brake stops in 1.7 m, the escape
  // 2 m beyond): not kept.
  EXPECT_NE(checked.plan(request(d3, 6.3, 2.1)).best().anchor, kKeepAnchor);

  // Not kept: with the option off, the default (an escape instead), without a time, off the path (0.3 m
  // aside, or 0.5 m/s slower), or when its rest is blocked too.
  const auto second_frame = [&](const CheckOptions& o, PlanRequest r) {
    CheckedPlanner c = planner(o);
    EXPECT_EQ(c.plan(request(d0, 0.0, 0.0)).best().anchor, 0);
    return c.plan(r).best().anchor;
  };
  EXPECT_FALSE(CheckOptions{}.keep_previous);  // the default
  EXPECT_EQ(second_frame(CheckOptions{}, request(d1, 1.5, 0.5)), kEscapeAnchor);
  PlanRequest untimed = request(d1, 1.5, 0.5);
  untimed.time_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(second_frame(keep, untimed), kEscapeAnchor);
  PlanRequest aside = request(d1, 1.5, 0.5);
  aside.position_world.y() = 0.3;
  EXPECT_NE(second_frame(keep, aside), kKeepAnchor);
  PlanRequest slower = request(d1, 1.5, 0.5);
  slower.velocity_body.x() = 2.5;
  EXPECT_NE(second_frame(keep, slower), kKeepAnchor);
  Scene nearer;
  nearer.pillar(8.3, 0.0, 0.3);  // the rest ends 0.2 m from it
  nearer.pose.position = Vec3(1.5, 0, 1.5);
  const world::DepthImage dn = nearer.depth();
  EXPECT_NE(second_frame(keep, request(dn, 1.5, 0.5)), kKeepAnchor);
  // A brake, or a new flight, forgets the path.
  CheckedPlanner forgetting = planner(keep);
  ASSERT_EQ(forgetting.plan(request(d0, 0.0, 0.0)).best().anchor, 0);
  forgetting.reset();
  EXPECT_EQ(forgetting.plan(request(d1, 1.5, 0.5)).best().anchor, kEscapeAnchor);
  Scene walled;  // a wall 2.6 m ahead of the vehicle 0.1 s along the path
  for (double y = -8; y <= 8; y += 0.3) walled.pillar(2.9, y, 0.2);
  walled.pose.position = Vec3(0.3, 0, 1.5);
  const world::DepthImage dw = walled.depth();
  CheckedPlanner braking = planner(keep);
  ASSERT_EQ(braking.plan(request(d0, 0.0, 0.0)).best().anchor, 0);
  ASSERT_EQ(braking.plan(request(dw, 0.3, 0.1)).best().anchor, kBrakeAnchor);  // the rest is walled off too
  EXPECT_NE(braking.plan(request(d1, 1.5, 0.5)).best().anchor, kKeepAnchor);
}

TEST(OpenSide, MeanNearestDepthOfTheMiddleBandPerHalf) {
  // Synthetic frames: each column's nearest hit in the band, capped at the range, no hit = range.
  Rng rng(5);
  const auto between = [&rng](int lo, int hi) { return lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo + 1))); };
  for (int trial = 0; trial < 50; ++trial) {
    world::DepthImage d;
    d.width = 2 * between(2, 40) + between(0, 1);  // odd widths too
    d.height = between(3, 30);
    d.depth.assign(static_cast<size_t>(d.width * d.height), world::DepthImage::kNoHit);
    for (auto& v : d.depth)
      if (rng.bernoulli(0.6)) v = static_cast<float>(rng.uniform(0.3, 30.0));
    const int band = between(0, d.height / 2);
    const double range = 20.0;
    double left = 0, right = 0;  // brute force
    for (int u = 0; u < d.width; ++u) {
      double nearest = range;
      for (int v = 0; v < d.height; ++v)
        if (std::abs(v - d.height / 2) <= band && d.at(u, v) < nearest) nearest = d.at(u, v);
      if (2 * u + 1 < d.width) left += nearest;
      if (2 * u + 1 > d.width) right += nearest;
    }
    EXPECT_EQ(open_side(d, band, range), left >= right ? 1 : -1) << "trial " << trial;
  }
  world::DepthImage empty;
  empty.width = 4, empty.height = 2;
  empty.depth.assign(8, world::DepthImage::kNoHit);
  EXPECT_EQ(open_side(empty, 1, 20.0), 1);  // a tie: left
  empty.depth.resize(7);
  EXPECT_NE(saga::testing::error_message([&] { open_side(empty, 1, 20.0); }).find("4x2"), std::string::npos);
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
  // with_check: off and not forced leaves the base as it is; forced wraps it.
  auto base = std::make_unique<ScriptedPlanner>(std::vector<std::pair<Vec3, double>>{});
  Planner* raw = base.get();
  const Config off = Config::from_string("check: {enabled: false}", "t.yaml");
  EXPECT_EQ(with_check(std::move(base), off, 4.0).get(), raw);
  EXPECT_EQ(with_check(std::make_unique<ScriptedPlanner>(std::vector<std::pair<Vec3, double>>{}), off, 4.0, true)->name(),
            "scripted+check");
  // Off by default: the paper's selection.
  EXPECT_EQ(with_check(std::make_unique<ScriptedPlanner>(std::vector<std::pair<Vec3, double>>{}), Config(), 4.0)->name(),
            "scripted");
  EXPECT_EQ(with_check(std::make_unique<ScriptedPlanner>(std::vector<std::pair<Vec3, double>>{}),
                       Config::from_string("check: {enabled: true}", "t.yaml"), 4.0)->name(),
            "scripted+check");
  EXPECT_THROW(with_check(std::make_unique<ScriptedPlanner>(std::vector<std::pair<Vec3, double>>{}), Config(), -1.0, true),
               Error);
}

TEST(FlightLimits, TrainingLimitsScaledToTheFlightSpeed) {
  const MotionLimits trained;  // 6 m/s, 6 m/s^2
  const MotionLimits at4 = flight_limits(Config(), 4.0);
  EXPECT_DOUBLE_EQ(at4.max_speed_mps, 4.0);
  EXPECT_DOUBLE_EQ(at4.max_accel_mps2, trained.max_accel_mps2 * (4.0 / 6.0) * (4.0 / 6.0));
  EXPECT_DOUBLE_EQ(flight_limits(Config(), 0.0).max_speed_mps, trained.max_speed_mps);  // 0: the training speed
  EXPECT_THROW(flight_limits(Config(), -1.0), Error);
  EXPECT_THROW(flight_limits(Config(), std::numeric_limits<double>::quiet_NaN()), Error);
}

}  // namespace
}  // namespace saga::plan
