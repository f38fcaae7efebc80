// saga_node given goals a vehicle meets: inside a pillar, behind the vehicle at speed; and a
// planner that throws on some frames.
// Part of test_ros: the same master (ros_harness.hpp), each case in its own namespace.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <quadrotor_msgs/PositionCommand.h>
#include <rosgraph_msgs/Clock.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "ros_harness.hpp"
#include "saga/core/types.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"

namespace {

using namespace std::chrono_literals;
using namespace saga_ros_test;

// A goal inside a pillar (the pillar nearest the start 8-20 m ahead, the sim node's own goal not
// published): the planner, choosing with the depth check, must not fly into it. After 25 s the
// flight has not ended in a collision, and the vehicle is outside the pillar's collision radius.
TEST(SagaNode, GoalInsideAPillarIsNotFlownInto) {
  using saga::Vec3;
  const saga::world::GeometricWorld w(saga::world::generate_pillars({}, 7));
  const Vec3 start = w.spec().start;
  const saga::world::Cylinder* pillar = nullptr;
  for (const auto& o : w.spec().obstacles)
    if (const auto* c = std::get_if<saga::world::Cylinder>(&o)) {
      const double ahead = c->base.x() - start.x(), side = std::abs(c->base.y() - start.y());
      if (ahead > 8.0 && ahead < 20.0 && side < 6.0 && (!pillar || ahead < pillar->base.x() - start.x())) pillar = c;
    }
  ASSERT_NE(pillar, nullptr) << "no pillar 8-20 m ahead of map 7's start";
  ros::NodeHandle nh;
  Inbox<std_msgs::String> sim_status(nh, "/inside/sim_status");
  Inbox<nav_msgs::Odometry> odom(nh, "/inside/odom");
  auto sim = node(SAGA_ROS_SIM_NODE, "/inside", "sim", {"_seed:=7", "_max_speed:=2", "_publish_goal:=false"});
  auto planner = node(SAGA_ROS_NODE, "/inside", "saga", {"_max_speed:=2", "_planner:=saga+check"});
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/inside/goal", 1, true);
  ASSERT_TRUE(wait_for([&] { return goal_pub.getNumSubscribers() > 0 && odom.size() > 0; }, 30)) << flight_logs("inside");
  geometry_msgs::PoseStamped g;
  g.pose.position.x = pillar->base.x(), g.pose.position.y = pillar->base.y(), g.pose.position.z = 1.5;
  goal_pub.publish(g);
  std::this_thread::sleep_for(25s);
  for (const auto& m : sim_status.all()) EXPECT_NE(m.data, "collision") << flight_logs("inside");
  const auto o = odom.all();
  ASSERT_FALSE(o.empty());
  const Vec3 p(o.back().pose.pose.position.x, o.back().pose.pose.position.y, o.back().pose.pose.position.z);
  const double clearance = w.distance(p);
  std::printf("goal inside a pillar %.1f m ahead: after 25 s the vehicle is %.2f m from the pillar's centre, "
              "clearance %.2f m\n", pillar->base.x() - start.x(), (p - pillar->base).head<2>().norm(), clearance);
  EXPECT_GT(clearance, 0.25);
  EXPECT_TRUE(planner->alive());
}

// A planner that throws on 15 frames in a row (~inject_planner_throw, 0.5 s at 30 Hz) four
// seconds into a closed-loop flight at 2 m/s: on the first throw the node brakes along its path
// (it keeps commanding, finite), and flies on once plans come again; no collision.
TEST(SagaNode, PlannerThrowingOnSomeFramesBrakesThenFliesOn) {
  ros::NodeHandle nh;
  Inbox<std_msgs::String> status(nh, "/throws/status"), sim_status(nh, "/throws/sim_status");
  Inbox<nav_msgs::Odometry> odom(nh, "/throws/odom");
  Inbox<quadrotor_msgs::PositionCommand> cmd(nh, "/throws/position_cmd");
  auto sim = node(SAGA_ROS_SIM_NODE, "/throws", "sim", {"_seed:=7", "_max_speed:=2"});
  auto planner = node(SAGA_ROS_NODE, "/throws", "saga",
                      {"_max_speed:=2", "_planner:=saga+check", "_inject_planner_throw:=120,15"});
  ASSERT_TRUE(wait_for([&] { return any_status_contains(status, "flying"); }, 30)) << flight_logs("throws");
  ASSERT_TRUE(wait_for([&] { return any_status_contains(status, "braking: planner failed: injected fault"); }, 20))
      << "no brake on the planner's throw: " << flight_logs("throws");
  // Back to flying after the brake: a "flying" after the first "braking: planner failed".
  const auto flew_on = [&] {
    bool braked = false;
    for (const auto& m : status.all()) {
      if (m.data.find("braking: planner failed") != std::string::npos) braked = true;
      if (braked && m.data == "flying") return true;
    }
    return false;
  };
  ASSERT_TRUE(wait_for(flew_on, 10)) << "not flying again after the faults: " << flight_logs("throws");
  std::this_thread::sleep_for(3s);
  for (const auto& m : sim_status.all()) EXPECT_NE(m.data, "collision") << flight_logs("throws");
  // Commands throughout, finite; the speed falls while the planner throws and rises after.
  const auto c = cmd.all();
  ASSERT_GT(c.size(), 200u);
  for (const auto& m : c)
    ASSERT_TRUE(std::isfinite(m.position.x) && std::isfinite(m.position.y) && std::isfinite(m.velocity.x) &&
                std::isfinite(m.velocity.y)) << "a command is not finite";
  const auto o = odom.all();
  double before = 0, least = 1e9, after = 0;
  {
    std::lock_guard<std::mutex> lock(status.mutex);
    // The brake's and the recovery's arrival times bound the windows.
    std::chrono::steady_clock::time_point braked{}, resumed{};
    for (size_t i = 0; i < status.messages.size(); ++i) {
      if (braked == std::chrono::steady_clock::time_point{} &&
          status.messages[i].data.find("braking: planner failed") != std::string::npos)
        braked = status.arrivals[i];
      else if (braked != std::chrono::steady_clock::time_point{} && status.messages[i].data == "flying") {
        resumed = status.arrivals[i];
        break;
      }
    }
    std::lock_guard<std::mutex> lock_odom(odom.mutex);
    for (size_t i = 0; i < odom.messages.size(); ++i) {
      const auto& v = odom.messages[i].twist.twist.linear;
      const double speed = std::hypot(v.x, v.y);
      if (odom.arrivals[i] < braked) before = std::max(before, speed);
      else if (odom.arrivals[i] <= resumed + 100ms) least = std::min(least, speed);
      else after = std::max(after, speed);
    }
    std::printf("planner throwing on 15 frames: %.2f m/s before, %.2f m/s at the least while braking (%.0f ms), "
                "%.2f m/s after\n", before, least, std::chrono::duration<double, std::milli>(resumed - braked).count(),
                after);
  }
  EXPECT_GT(before, 1.0);
  EXPECT_LT(least, before - 0.3);  // it braked
  EXPECT_GT(after, least + 0.3);   // and flew on
  EXPECT_TRUE(planner->alive());
  EXPECT_TRUE(sim->alive());
  (void)o;
}

// A goal behind the vehicle at speed: a closed-loop flight at 4 m/s (saga+check, map 7) is given,
// once it flies faster than 3 m/s, the point it started from as its goal (the sim node's own goal
// ahead no longer published). The node must slow, turn (its yaw no faster than the limit) and fly
// back to the new goal and stop there without a collision, its commands finite throughout.
TEST(SagaNode, GoalBehindAtSpeedIsFlownBackToWithoutCollision) {
  ros::NodeHandle nh;
  Inbox<std_msgs::String> status(nh, "/behind/status"), sim_status(nh, "/behind/sim_status");
  Inbox<nav_msgs::Odometry> odom(nh, "/behind/odom");
  Inbox<quadrotor_msgs::PositionCommand> cmd(nh, "/behind/position_cmd");
  const saga::world::GeometricWorld w(saga::world::generate_pillars({}, 7));
  const saga::Vec3 start = w.spec().start;
  auto sim = node(SAGA_ROS_SIM_NODE, "/behind", "sim", {"_seed:=7", "_max_speed:=4"});
  auto planner = node(SAGA_ROS_NODE, "/behind", "saga", {"_max_speed:=4", "_planner:=saga+check"});
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/behind/goal", 1, true);
  const auto speed_of = [](const nav_msgs::Odometry& o) {
    return std::hypot(o.twist.twist.linear.x, o.twist.twist.linear.y);
  };
  ASSERT_TRUE(wait_for([&] {
    const auto o = odom.all();
    return !o.empty() && speed_of(o.back()) > 3.0;
  }, 40)) << "the flight never reached 3 m/s: " << flight_logs("behind");
  const auto turned_at = std::chrono::steady_clock::now();
  const nav_msgs::Odometry then = odom.all().back();
  geometry_msgs::PoseStamped g;
  g.pose.position.x = start.x(), g.pose.position.y = start.y(), g.pose.position.z = start.z();
  goal_pub.publish(g);
  const auto distance_to_goal = [&](const nav_msgs::Odometry& o) {
    return std::hypot(o.pose.pose.position.x - start.x(), o.pose.pose.position.y - start.y());
  };
  const bool back = wait_for([&] {
    const auto o = odom.all();
    return distance_to_goal(o.back()) < 1.0 && speed_of(o.back()) < 0.3;
  }, 40);
  for (const auto& m : sim_status.all()) ASSERT_NE(m.data, "collision") << flight_logs("behind");
  ASSERT_TRUE(back) << "not back at the start, at rest, 40 s after the goal behind: " << flight_logs("behind");
  // The speed along the old heading after the goal changed: when it first falls below zero.
  const double hx = then.twist.twist.linear.x / speed_of(then), hy = then.twist.twist.linear.y / speed_of(then);
  double reversed_s = -1, farthest = 0;
  {
    std::lock_guard<std::mutex> lock(odom.mutex);
    for (size_t i = 0; i < odom.messages.size(); ++i) {
      if (odom.arrivals[i] < turned_at) continue;
      const auto& m = odom.messages[i];
      farthest = std::max(farthest, distance_to_goal(m));
      if (reversed_s < 0 && m.twist.twist.linear.x * hx + m.twist.twist.linear.y * hy < 0)
        reversed_s = std::chrono::duration<double>(odom.arrivals[i] - turned_at).count();
    }
  }
  const auto c = cmd.all();
  for (const auto& m : c)
    ASSERT_TRUE(std::isfinite(m.position.x) && std::isfinite(m.position.y) && std::isfinite(m.velocity.x) &&
                std::isfinite(m.yaw)) << "a command is not finite";
  const double excess = yaw_excess(c);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - turned_at).count();
  std::printf("goal behind at %.2f m/s, %.1f m past it: moving back after %.2f s, overshoot to %.1f m from it, "
              "back at rest after %.1f s; yaw at most %.3f rad beyond its rate limit\n", speed_of(then),
              distance_to_goal(then), reversed_s, farthest, took, excess);
  EXPECT_GE(reversed_s, 0.0);
  // The lattice fans 45 degrees either side of the heading and the yaw turns at most 90 deg/s, so
  // the vehicle comes back along an arc in what its camera sees, not straight back into the unseen:
  // measured 3.3 s and 5.6 m beyond the point where the goal changed (docs/ros.md).
  EXPECT_LT(reversed_s, 6.0);
  EXPECT_LT(farthest - distance_to_goal(then), 12.0);
  EXPECT_LE(excess, 0.02);
  EXPECT_TRUE(planner->alive());
}

}  // namespace
