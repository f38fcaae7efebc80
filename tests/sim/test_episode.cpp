#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/safety/arrival_planner.hpp"
#include "saga/plan/safety/depth_check.hpp"
#include "saga/sim/episode.hpp"
#include "test_planners.hpp"

namespace saga::sim {
namespace {

using testing::open_map;

using testing::GoalPlanner;


TEST(Episode, ReachesTheGoalOnAnEmptyMap) {
  const world::GeometricWorld w(open_map());
  for (bool ideal : {true, false}) {
    GoalPlanner p(3.0);
    EpisodeConfig c;
    c.max_speed_mps = 3.0;
    c.ideal_tracking = ideal;
    const EpisodeResult r = run_episode(w, p, c);
    EXPECT_EQ(r.outcome, EpisodeOutcome::kSuccess) << (ideal ? "ideal" : "dynamics");
    // A path is never shorter than the straight line to the goal radius.
    EXPECT_GE(r.metrics.length_m, 70.0 - 1.5 - 1e-9);
    EXPECT_LT(r.metrics.length_m, 70.5);
    // Avg./Min. Safety leave the ground out: with no obstacle at all they are infinite.
    EXPECT_TRUE(std::isinf(r.metrics.avg_clearance_m));
    EXPECT_TRUE(std::isinf(r.metrics.min_clearance_m));
    EXPECT_GT(r.plans, 600);                           // 30 Hz over ~23 s
    EXPECT_LT(r.metrics.max_speed_mps, 3.0 * 1.4);  // the test planner's quintics overshoot a little
    EXPECT_GT(r.end_time_s, 68.5 / 3.0);
  }
}

// Heads at constant speed for a point 3 m beside the goal and never slows: it passes the goal
// outside the arrival radius and then hovers about that point, never within 1.5 m of the goal.
class PassingPlanner final : public plan::Planner {
 public:
  plan::PlanResult plan(const plan::PlanRequest& r) override {
    const Vec3 aim = r.goal_body + r.R_wb.transpose() * Vec3(0, 3, 0);
    const double T = 2.0, speed = std::min(3.0, aim.norm() / T);
    State start, end;
    start.velocity = r.velocity_body;
    start.acceleration = r.accel_body;
    end.position = speed * T * aim.normalized();
    end.velocity = speed * aim.normalized();
    plan::PlanResult res;
    plan::Candidate c;
    c.anchor = 3;
    c.trajectory = Quintic(start, end, T);
    res.candidates.push_back(c);
    res.chosen = 0;
    return res;
  }
  std::string name() const override { return "passing"; }
};

TEST(Episode, TheArrivalPhaseTurnsAPlannerThatMissesTheGoalIntoASuccess) {
  const world::GeometricWorld w(open_map());
  EpisodeConfig c;
  c.max_speed_mps = 3.0;
  PassingPlanner alone;
  const EpisodeResult missed = run_episode(w, alone, c);
  EXPECT_EQ(missed.outcome, EpisodeOutcome::kTimeout);
  double closest = 1e9;
  for (const auto& p : missed.trace) closest = std::min(closest, (p.position - open_map().goal).norm());
  EXPECT_GT(closest, 2.0);
  const MotionLimits limits = MotionLimits{}.scaled(3.0 / MotionLimits{}.max_speed_mps);
  plan::ArrivalPlanner arriving(std::make_unique<PassingPlanner>(), plan::ArrivalOptions{}, limits, world::CameraConfig{});
  const EpisodeResult r = run_episode(w, arriving, c);
  EXPECT_EQ(r.outcome, EpisodeOutcome::kSuccess);
  // The stop took over within its radius and slowed the vehicle down on the way in.
  int arrival_plans = 0;
  for (const auto& p : r.trace) {
    if (p.planned && p.source == plan::PlanSource::kArrival) {
      ++arrival_plans;
      EXPECT_LT((p.position - open_map().goal).norm(), plan::ArrivalOptions{}.radius_m + 0.1);
    }
  }
  EXPECT_GT(arrival_plans, 10);
  EXPECT_LT(r.trace.back().velocity.norm(), 2.0);
  EXPECT_LE(r.metrics.max_speed_mps, 3.0 * 1.1);
}

TEST(Episode, FlyingIntoAPillarIsACollisionAtTheRightTime) {
  world::MapSpec m = open_map();
  m.obstacles.emplace_back(world::Cylinder{Vec3(-20, 0, 0), Vec3(-20, 0, 8), 0.5});
  const world::GeometricWorld w(m);
  GoalPlanner p(2.0, Vec3::UnitX());
  EpisodeConfig c;
  c.ideal_tracking = true;
  c.max_speed_mps = 2.0;
  const EpisodeResult r = run_episode(w, p, c);
  ASSERT_EQ(r.outcome, EpisodeOutcome::kCollision);
  // At 2 m/s from x = -35 the centre comes within 0.25 m of the surface (x = -20.75) at
  // t = 14.25 / 2 s; collisions are checked every millisecond and reported at the next tick.
  const Vec3 end = r.trace.back().position;
  EXPECT_NEAR(end.x(), -20.75, 0.003);
  EXPECT_GE(r.end_time_s, 7.125);
  EXPECT_LE(r.end_time_s, 7.125 + 0.02 + 1e-9);
}

TEST(Episode, TheDepthCheckTakesAPlannerThatAimsThroughAPillarAroundIt) {
  world::MapSpec m = open_map();
  m.obstacles.emplace_back(world::Cylinder{Vec3(-20, 0, 0), Vec3(-20, 0, 8), 0.5});
  const world::GeometricWorld w(m);
  EpisodeConfig c;
  c.max_speed_mps = 2.0;
  const MotionLimits limits = MotionLimits{}.scaled(2.0 / MotionLimits{}.max_speed_mps);
  plan::CheckedPlanner checked(std::make_unique<GoalPlanner>(2.0), plan::CheckOptions{},
                               world::CameraConfig{}, limits);
  const EpisodeResult r = run_episode(w, checked, c);
  EXPECT_EQ(r.outcome, EpisodeOutcome::kSuccess);
  int escapes = 0;
  for (const auto& p : r.trace) escapes += p.planned && p.source == plan::PlanSource::kEscape;
  EXPECT_GT(escapes, 0);
  // The frames kept it 0.5 m from the pillar's surface, less what one frame cannot see.
  double closest = 1e9;
  for (const auto& p : r.trace) closest = std::min(closest, (p.position - Vec3(-20, 0, p.position.z())).norm() - 0.5);
  EXPECT_GT(closest, 0.4);
}

TEST(Episode, SeededSensorNoiseIsDeterministicAndChangesTheFlight) {
  const world::GeometricWorld w(open_map());
  EpisodeConfig c;
  c.max_speed_mps = 3.0;
  c.start.from = plan::PlanFrom::kOdometry;
  c.timeout_factor = 0.1;  // a 10 s flight is enough
  GoalPlanner p(3.0);
  const EpisodeResult clean = run_episode(w, p, c);
  c.odometry.position_sigma_m = 0.05;
  c.odometry.velocity_sigma_mps = 0.05;
  c.depth_noise = true;
  c.noise_seed = 3;
  const EpisodeResult a = run_episode(w, p, c), b = run_episode(w, p, c);
  c.noise_seed = 4;
  const EpisodeResult other = run_episode(w, p, c);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (size_t k = 0; k < a.trace.size(); ++k) ASSERT_EQ(a.trace[k].position, b.trace[k].position);
  EXPECT_NE(a.trace.back().position, clean.trace.back().position);
  EXPECT_NE(a.trace.back().position, other.trace.back().position);
  // Every plan starts at a noisy position, so 5 cm of noise random-walks over ~370 plans:
  // about 5 cm x sqrt(370) = 1 m, not tens of metres.
  EXPECT_LT((a.trace.back().position - clean.trace.back().position).norm(), 3.0);
}

TEST(Episode, TimeoutAndLeavingTheMap) {
  const world::GeometricWorld w(open_map());
  class Still final : public plan::Planner {
   public:
    plan::PlanResult plan(const plan::PlanRequest& req) override {
      times.push_back(req.time_s);
      plan::PlanResult r;
      r.status = plan::PlanStatus::kNoFeasibleCandidate;
      return r;
    }
    std::string name() const override { return "still"; }
    std::vector<double> times;  // each request's time_s
  } still;
  EpisodeConfig c;
  c.ideal_tracking = true;
  c.timeout_factor = 0.01;
  c.timeout_extra_s = 1.0;
  const EpisodeResult r = run_episode(w, still, c);
  EXPECT_EQ(r.outcome, EpisodeOutcome::kTimeout);
  EXPECT_EQ(r.failed_plans, r.plans);
  EXPECT_NEAR(r.trace.back().position.x(), -35.0, 1e-9);  // hovered in place
  // Every request carries the time of its frame: the k-th at the first control tick at or after
  // k camera periods.
  ASSERT_EQ(still.times.size(), static_cast<size_t>(r.plans));
  for (size_t k = 0; k < still.times.size(); ++k) {
    EXPECT_GE(still.times[k], k / c.camera_rate_hz - 1e-9) << k;
    EXPECT_LT(still.times[k], k / c.camera_rate_hz + 1.0 / c.control_rate_hz) << k;
  }
  // Flying sideways (body +y; the yaw follows the velocity, so the vehicle turns away) leaves the map.
  world::MapSpec m = open_map();
  m.start = Vec3(-35, 15, 1.5);
  m.goal = Vec3(35, 15, 1.5);
  GoalPlanner sideways(3.0, Vec3::UnitY());
  EpisodeConfig c2;
  c2.ideal_tracking = true;
  c2.map_margin_m = 1.0;
  const EpisodeResult out = run_episode(world::GeometricWorld(m), sideways, c2);
  EXPECT_EQ(out.outcome, EpisodeOutcome::kLeftMap);
  EXPECT_FALSE(m.bounds.expanded(1.0).contains(out.trace.back().position));
  EXPECT_TRUE(m.bounds.expanded(1.0).contains(out.trace[out.trace.size() - 2].position));
}

// Hovers in place, asking to look `look_rad` aside on every frame before `until_s`, nothing after.
class LookingPlanner final : public plan::Planner {
 public:
  LookingPlanner(double look_rad, double until_s) : look_(look_rad), until_(until_s) {}
  plan::PlanResult plan(const plan::PlanRequest&) override {
    plan::PlanResult r;
    plan::Candidate c;
    c.trajectory = Quintic(State{}, State{}, 1.0);  // stay
    r.candidates.push_back(c);
    r.chosen = 0;
    if (frames_++ * (1.0 / 30.0) < until_ - 1e-9) r.look_yaw_rad = look_;
    return r;
  }
  std::string name() const override { return "looking"; }

 private:
  double look_, until_;
  int frames_ = 0;
};

// Ideal tracking on the open map, ending after about `seconds` (the timeout).
EpisodeConfig short_ideal_flight(double seconds) {
  EpisodeConfig c;
  c.ideal_tracking = true;
  c.timeout_factor = 0.01;
  c.timeout_extra_s = seconds;
  return c;
}

TEST(Episode, ThePlannerCanAskToLookAside) {
  const world::GeometricWorld w(open_map());
  EpisodeConfig c = short_ideal_flight(4.0);
  const double rate = c.yaw.rate_limit_rps, dt = 1.0 / c.control_rate_hz;
  const auto wrap = [](double a) { return std::remainder(a, 2.0 * kPi); };
  // Asked on every frame: it turns left at the rate limit, a new 60 deg once it reaches one (on
  // the next frame), so after 3 s it has turned more than 60 deg and at most the rate limit allows.
  LookingPlanner left(deg2rad(60), 1e9);
  const EpisodeResult r = run_episode(w, left, c);
  double turned = 0;
  for (size_t k = 1; k < r.trace.size(); ++k) {
    const double step = wrap(r.trace[k].yaw_rad - r.trace[k - 1].yaw_rad);
    EXPECT_GE(step, -1e-12);
    EXPECT_LE(step, rate * dt + 1e-12);
    if (r.trace[k].t <= 3.0 + 1e-9) turned += step;
  }
  EXPECT_GT(turned, deg2rad(120) + 1e-6);
  EXPECT_LE(turned, rate * 3.0 + 1e-9);
  // To the right, then nothing asked after 0.5 s: dropped at once (look_until_reached off), it
  // turns back to the goal (yaw 0) and stays.
  c.yaw.look_until_reached = false;
  LookingPlanner briefly(-deg2rad(60), 0.5);
  const EpisodeResult b = run_episode(w, briefly, c);
  double lowest = 0;
  for (const auto& p : b.trace) lowest = std::min(lowest, p.yaw_rad);
  EXPECT_LT(lowest, -deg2rad(40));
  EXPECT_GT(lowest, -deg2rad(60) - 1e-9);
  EXPECT_NEAR(b.trace.back().yaw_rad, 0.0, 1e-9);
  // Held until reached, the same request is finished first (45 deg in the 0.5 s, then on to 60
  // at the rate limit), and then given back.
  c.yaw.look_until_reached = true;
  LookingPlanner held(-deg2rad(60), 0.5);
  const EpisodeResult h = run_episode(w, held, c);
  lowest = 0;
  double lowest_at = 0;
  for (const auto& p : h.trace)
    if (p.yaw_rad < lowest) lowest = p.yaw_rad, lowest_at = p.t;
  EXPECT_NEAR(lowest, -deg2rad(60), 1e-9);
  EXPECT_NEAR(lowest_at, deg2rad(60) / rate, 2 * dt);
  EXPECT_NEAR(h.trace.back().yaw_rad, 0.0, 1e-9);
}

// Flies at 2 m/s towards world +y (90 deg from the goal's +x), whatever the goal; counts resets.
class SidewaysPlanner final : public plan::Planner {
 public:
  plan::PlanResult plan(const plan::PlanRequest& r) override {
    ++plans_;
    const Vec3 dir = r.R_wb.transpose() * Vec3(0, 1, 0);
    State start, end;
    start.velocity = r.velocity_body;
    start.acceleration = r.accel_body;
    end.position = 4.0 * dir;
    end.velocity = 2.0 * dir;
    plan::PlanResult res;
    plan::Candidate c;
    c.trajectory = Quintic(start, end, 2.0);
    res.candidates.push_back(c);
    res.chosen = 0;
    return res;
  }
  std::string name() const override { return "sideways"; }
  void reset() override { ++resets_, plans_ = 0; }
  int resets_ = 0, plans_ = 0;
};

TEST(Episode, TheYawKeepsTheVelocityInViewAndEveryFlightStartsWithAReset) {
  const world::GeometricWorld w(open_map());
  EpisodeConfig c = short_ideal_flight(6.0);
  c.yaw.policy = plan::YawPolicy::kBlend;
  // Goal at yaw 0, velocity at 90 deg: the blend (w = 0.5) settles at 45 deg; held within 30 deg
  // of the velocity, at 60.
  SidewaysPlanner p;
  for (double limit : {180.0, 30.0}) {
    c.yaw.max_yaw_from_velocity_deg = limit;
    const EpisodeResult r = run_episode(w, p, c);
    EXPECT_EQ(p.resets_, limit == 180.0 ? 1 : 2);
    EXPECT_GT(p.plans_, 100);  // this flight's plans only: the reset came first
    const TracePoint& last = r.trace.back();
    ASSERT_GT(last.command_velocity.norm(), 1.9);
    const double velocity_dir = std::atan2(last.command_velocity.y(), last.command_velocity.x());
    EXPECT_NEAR(velocity_dir, kPi / 2, 0.02);
    // The blend of the goal direction (from the true position) and the velocity's, or the limit.
    const Vec3 to_goal = w.spec().goal - last.position;
    const double goal_dir = std::atan2(to_goal.y(), to_goal.x());
    const double blend = std::atan2(std::sin(goal_dir) + std::sin(velocity_dir), std::cos(goal_dir) + std::cos(velocity_dir));
    const double expected = limit == 180.0 ? blend : velocity_dir - deg2rad(30);
    EXPECT_NEAR(last.yaw_rad, expected, 0.01) << limit;
  }
  // YOPO's policy settles where the heading is its own target: psi = heading of
  // v_hat + (6 |gamma - psi| / pi) g_hat, between the velocity's direction and the goal's.
  c = short_ideal_flight(6.0);
  ASSERT_EQ(c.yaw.policy, plan::YawPolicy::kYopo);
  {
    const EpisodeResult r = run_episode(w, p, c);
    const TracePoint& last = r.trace.back();
    const auto target = plan::yaw_heading_target(c.yaw, last.yaw_rad, last.command_velocity, w.spec().goal - last.position);
    ASSERT_TRUE(target.has_value());
    EXPECT_NEAR(*target, last.yaw_rad, 0.01);
    const double velocity_dir = std::atan2(last.command_velocity.y(), last.command_velocity.x());
    EXPECT_GT(last.yaw_rad, 0.1);
    EXPECT_LT(last.yaw_rad, velocity_dir - 0.1);
  }
  EpisodeConfig bad;
  EXPECT_THROW(read_episode_config(Config::from_string("episode: {yaw_policy: spin}", "t.yaml")), Error);
  bad.yaw.max_yaw_from_velocity_deg = 200;
  EXPECT_THROW(bad.validate(), Error);
  bad.yaw.max_yaw_from_velocity_deg = 30;
  bad.yaw.goal_yaw_weight = 1.5;
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace saga::sim

namespace saga::sim {
namespace {

TEST(SimConfigFile, DefaultFileEqualsBuiltInDefaults) {
  const Config file = Config::load(std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml");
  const Config none;
  const EpisodeConfig a = read_episode_config(file), b = read_episode_config(none);
  EXPECT_EQ(a.max_speed_mps, b.max_speed_mps);
  EXPECT_EQ(a.collision_distance_m, b.collision_distance_m);
  EXPECT_DOUBLE_EQ(a.yaw.rate_limit_rps, b.yaw.rate_limit_rps);
  EXPECT_EQ(a.yaw.goal_yaw_weight, b.yaw.goal_yaw_weight);
  EXPECT_EQ(a.yaw.policy, b.yaw.policy);
  EXPECT_EQ(a.yaw.max_yaw_from_velocity_deg, b.yaw.max_yaw_from_velocity_deg);
  EXPECT_EQ(a.yaw.look_until_reached, b.yaw.look_until_reached);
  EXPECT_EQ(a.odometry.rate_hz, b.odometry.rate_hz);
  EXPECT_EQ(a.odometry.delay_s, b.odometry.delay_s);
  EXPECT_EQ(a.start.from, b.start.from);
  EXPECT_EQ(a.start.reanchor_position_m, b.start.reanchor_position_m);
  EXPECT_EQ(a.depth_noise, b.depth_noise);
  const QuadrotorParams qa = read_quadrotor_params(file), qb = read_quadrotor_params(none);
  EXPECT_EQ(qa.mass_kg, qb.mass_kg);
  EXPECT_EQ(qa.inertia, qb.inertia);
  EXPECT_DOUBLE_EQ(qa.drag_coefficient, qb.drag_coefficient);
  EXPECT_DOUBLE_EQ(qa.max_thrust_n, qb.max_thrust_n);
  EXPECT_DOUBLE_EQ(qa.motor_time_constant_s, qb.motor_time_constant_s);
  const ControllerGains ga = read_controller_gains(file), gb = read_controller_gains(none);
  EXPECT_EQ(ga.kx, gb.kx);
  EXPECT_EQ(ga.kOm, gb.kOm);
  const plan::ArrivalOptions aa = plan::read_arrival_options(file), ab = plan::read_arrival_options(none);
  EXPECT_EQ(aa.enabled, ab.enabled);
  EXPECT_EQ(aa.radius_m, ab.radius_m);
  EXPECT_EQ(aa.clearance_m, ab.clearance_m);
  EXPECT_EQ(aa.blind_radius_m, ab.blind_radius_m);
  EXPECT_EQ(aa.duration_step_s, ab.duration_step_s);
  EXPECT_EQ(aa.max_duration_s, ab.max_duration_s);
  const plan::CheckOptions ca = plan::read_check_options(file), cb = plan::read_check_options(none);
  EXPECT_EQ(ca.enabled, cb.enabled);
  EXPECT_EQ(ca.clearance_m, cb.clearance_m);
  EXPECT_EQ(ca.blind_radius_m, cb.blind_radius_m);
  EXPECT_EQ(ca.brake, cb.brake);
  EXPECT_EQ(ca.escape_m, cb.escape_m);
  EXPECT_EQ(ca.reach_m, cb.reach_m);
  EXPECT_EQ(ca.look_deg, cb.look_deg);
  EXPECT_EQ(ca.memory_frames, cb.memory_frames);
  EXPECT_EQ(ca.keep_turning, cb.keep_turning);
  EXPECT_EQ(ca.keep_previous, cb.keep_previous);
}
}  // namespace
}  // namespace saga::sim
