// saga_node under the faults of time and load a vehicle meets: stamps in the future and out of
// order, simulated time jumping back, a goal changed every frame, a message storm (the goals it
// is given and a planner that throws: test_ros_goals.cpp).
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

// Stamps a vehicle may send: odometry stamped 100 s in the future and depth frames stamped out of
// order (each 0.5 s before the one before it). The node keeps time by arrival, so it plans on
// them as on any, and its stale-odometry failsafe still brakes within 0.3 s of the last odometry
// (a failsafe that trusted the stamps would wait 100 s).
TEST(SagaNode, StampsInTheFutureOrOutOfOrderDoNotDefeatTheFailsafes) {
  using saga::Vec3;
  ros::NodeHandle nh;
  Inbox<std_msgs::String> status(nh, "/stamps/status");
  FedPlanner fed(nh, "/stamps", {"_max_speed:=2"});
  ASSERT_TRUE(fed.connected([&] { return status.sub.getNumPublishers() > 0; }))
      << "saga_node did not connect (" << fed.log << ")";
  const Vec3 start = fed.start;
  sensor_msgs::Image& frame = fed.frame;
  ros::Publisher &odom_pub = fed.odom, &depth_pub = fed.depth;
  fed.send_goal(start + Vec3(10, 0, 0));
  nav_msgs::Odometry o = odometry(start);
  const ros::Time base = ros::Time::now();
  for (int k = 0; k < 200; ++k) {  // 2 s: odometry at 100 Hz, depth at ~33 Hz
    o.header.stamp = ros::Time::now() + ros::Duration(100.0);
    odom_pub.publish(o);
    if (k % 3 == 0) {
      frame.header.stamp = base - ros::Duration(0.5 * (k / 3));
      depth_pub.publish(frame);
    }
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(any_status_contains(status, "flying")) << "no plan on these stamps (" << kWork << "/stamps_saga.log)";
  EXPECT_FALSE(any_status_contains(status, "braking")) << "braked while odometry and depth came";
  const auto last_odom = std::chrono::steady_clock::now();
  for (int k = 0; k < 30; ++k) {  // depth goes on, odometry has stopped
    frame.header.stamp = base - ros::Duration(0.5 * (70 + k));
    depth_pub.publish(frame);
    std::this_thread::sleep_for(30ms);
  }
  std::chrono::steady_clock::time_point brake{};
  {
    std::lock_guard<std::mutex> lock(status.mutex);
    for (size_t i = 0; i < status.messages.size(); ++i)
      if (status.messages[i].data.find("braking: odometry") != std::string::npos) {
        brake = status.arrivals[i];
        break;
      }
  }
  ASSERT_NE(brake, std::chrono::steady_clock::time_point{}) << "no brake after odometry stopped (" << kWork
                                                            << "/stamps_saga.log)";
  const double gap = std::chrono::duration<double>(brake - last_odom).count();
  std::printf("odometry stamped 100 s ahead: braked %.3f s after the last odometry\n", gap);
  EXPECT_LT(gap, 0.3);
  EXPECT_GT(gap, 0.0);
}

// Simulated time (/use_sim_time, the test's /clock) that jumps back 500 s mid-flight, as a
// simulator reset does: the node says so, moves its own times with it and flies on from the
// fresh messages (no brake), and its stale-odometry failsafe still brakes ~0.2 s after the last
// odometry of the new time line (one that trusted the old stamps would wait 500 s).
TEST(SagaNode, ClockJumpingBackIsFollowedNotFlownInto) {
  using saga::Vec3;
  ros::NodeHandle nh;
  ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::param::set("/use_sim_time", true);  // read by the node at its start only
  Inbox<std_msgs::String> status(nh, "/jump/status");
  FedPlanner fed(nh, "/jump", {"_max_speed:=2"});
  const bool connected =
      fed.connected([&] { return clock_pub.getNumSubscribers() > 0 && status.sub.getNumPublishers() > 0; });
  ros::param::del("/use_sim_time");
  ASSERT_TRUE(connected) << "saga_node did not connect (" << fed.log << ")";
  const Vec3 start = fed.start;
  sensor_msgs::Image& frame = fed.frame;
  ros::Publisher &odom_pub = fed.odom, &depth_pub = fed.depth;
  auto& planner = fed.planner;
  fed.send_goal(start + Vec3(10, 0, 0));
  nav_msgs::Odometry o = odometry(start);
  double sim_t = 1000.0;
  // One 10 ms step of simulated time: the clock, odometry, and a frame every third step.
  const auto step = [&](int k, bool with_odom) {
    rosgraph_msgs::Clock c;
    c.clock = ros::Time(sim_t);
    clock_pub.publish(c);
    if (with_odom) {
      o.header.stamp = c.clock;
      odom_pub.publish(o);
    }
    if (k % 3 == 0) {
      frame.header.stamp = c.clock;
      depth_pub.publish(frame);
    }
    sim_t += 0.01;
    std::this_thread::sleep_for(10ms);
  };
  for (int k = 0; k < 200; ++k) step(k, true);  // 2 s at t = 1000 s
  ASSERT_TRUE(any_status_contains(status, "flying")) << "no plan in simulated time (" << kWork << "/jump_saga.log)";
  sim_t = 500.0;  // the reset
  const size_t statuses = status.size();
  for (int k = 0; k < 200; ++k) step(k, true);  // 2 s at t = 500 s
  const auto after = status.all();
  bool said = false, braked = false, flying = false;
  for (size_t i = statuses; i < after.size(); ++i) {
    const auto at = after[i].data.find("clock jumped back by ");
    if (at != std::string::npos) {  // from ~1001.99 s (the last clock the node saw) to 500 s
      const double back = std::atof(after[i].data.c_str() + at + 21);
      said |= back > 501.0 && back < 502.5;
    }
    braked |= after[i].data.find("braking") != std::string::npos;
    flying |= after[i].data == "flying";
  }
  EXPECT_TRUE(said) << "the jump was not said (" << kWork << "/jump_saga.log)";
  EXPECT_FALSE(braked) << "braked on the jump though fresh odometry and depth came";
  EXPECT_TRUE(flying) << "no plan after the jump";
  const auto last_odom = std::chrono::steady_clock::now();
  for (int k = 0; k < 60; ++k) step(k, false);  // odometry stops
  std::chrono::steady_clock::time_point brake{};
  {
    std::lock_guard<std::mutex> lock(status.mutex);
    for (size_t i = statuses; i < status.messages.size(); ++i)
      if (status.messages[i].data.find("braking: odometry") != std::string::npos) {
        brake = status.arrivals[i];
        break;
      }
  }
  ASSERT_NE(brake, std::chrono::steady_clock::time_point{}) << "no brake after odometry stopped";
  const double gap = std::chrono::duration<double>(brake - last_odom).count();
  std::printf("clock jumped back 500 s: said, flew on; braked %.3f s after the last odometry\n", gap);
  EXPECT_LT(gap, 0.3);
  EXPECT_TRUE(planner->alive());
}

// A goal changed with every depth frame, between left, right and behind the vehicle: each is
// taken ("goal set"), the commands stay finite and the yaw keeps its rate limit however the goal
// jumps.
TEST(SagaNode, GoalChangedEveryFrameKeepsCommandsFiniteAndTheYawLimit) {
  using saga::Vec3;
  ros::NodeHandle nh;
  Inbox<std_msgs::String> status(nh, "/goals/status");
  Inbox<quadrotor_msgs::PositionCommand> commands(nh, "/goals/position_cmd");
  FedPlanner fed(nh, "/goals", {"_max_speed:=2"});
  ASSERT_TRUE(fed.connected([&] { return commands.sub.getNumPublishers() > 0; }))
      << "saga_node did not connect (" << fed.log << ")";
  const Vec3 start = fed.start;
  ros::Publisher& odom_pub = fed.odom;
  auto& planner = fed.planner;
  const Vec3 goals[] = {{10, 8, 0}, {10, -8, 0.5}, {-12, 0, 0}, {3, 0, 2}};
  nav_msgs::Odometry o = odometry(start);
  for (int k = 0; k < 300; ++k) {  // 3 s: odometry at 100 Hz, a depth frame and a new goal at ~33 Hz
    o.header.stamp = ros::Time::now();
    odom_pub.publish(o);
    if (k % 3 == 0) {
      fed.send_goal(start + goals[(k / 3) % 4]);
      fed.depth.publish(fed.frame);
    }
    std::this_thread::sleep_for(10ms);
  }
  const auto c = commands.all();
  ASSERT_GT(c.size(), 100u) << "the commands stopped (" << kWork << "/goals_saga.log)";
  for (const auto& m : c) {
    ASSERT_TRUE(std::isfinite(m.position.x) && std::isfinite(m.position.y) && std::isfinite(m.position.z) &&
                std::isfinite(m.velocity.x) && std::isfinite(m.velocity.y) && std::isfinite(m.velocity.z) &&
                std::isfinite(m.yaw))
        << "a command that is not finite";
  }
  EXPECT_TRUE(any_status_contains(status, "goal set"));
  EXPECT_TRUE(any_status_contains(status, "flying"));
  const double excess = yaw_excess(c);
  std::printf("goal changed every frame: %zu commands, at most %.3f rad beyond the yaw rate limit\n", c.size(), excess);
  EXPECT_LE(excess, 0.02) << "the yaw turned faster than its rate limit";
  EXPECT_TRUE(planner->alive());
}

// A message storm: depth at ~4-5x its rate (one every 7 ms of the test's loop) and odometry at
// ~1 kHz for 10 s. What the node cannot plan is dropped (its depth subscription holds 2 frames),
// not queued: the latency from a frame's stamp to its command stays bounded, the 50 Hz commands
// go on, and its memory does not grow.
TEST(SagaNode, StormOfDepthAndOdometryKeepsLatencyAndMemoryBounded) {
  using saga::Vec3;
  ros::NodeHandle nh;
  Inbox<std_msgs::String> status(nh, "/storm/status");
  Inbox<quadrotor_msgs::PositionCommand> commands(nh, "/storm/position_cmd");
  FedPlanner fed(nh, "/storm", {"_max_speed:=2"});
  ASSERT_TRUE(fed.connected([&] { return commands.sub.getNumPublishers() > 0; }))
      << "saga_node did not connect (" << fed.log << ")";
  const Vec3 start = fed.start;
  sensor_msgs::Image& frame = fed.frame;
  ros::Publisher &odom_pub = fed.odom, &depth_pub = fed.depth;
  auto& planner = fed.planner;
  fed.send_goal(start + Vec3(10, 0, 0));
  nav_msgs::Odometry o = odometry(start);
  const auto t0 = std::chrono::steady_clock::now();
  long rss_early = 0;
  size_t commands_early = 0;
  int frames = 0;
  for (int k = 0; std::chrono::steady_clock::now() - t0 < 10s; ++k) {
    o.header.stamp = ros::Time::now();
    odom_pub.publish(o);
    if (k % 7 == 0) {
      frame.header.stamp = ros::Time::now();
      depth_pub.publish(frame);
      ++frames;
    }
    if (rss_early == 0 && std::chrono::steady_clock::now() - t0 > 2s) {
      rss_early = planner->rss_kb();
      commands_early = commands.size();
    }
    std::this_thread::sleep_for(1ms);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long rss_late = planner->rss_kb();
  const size_t commands_storm = commands.size() - commands_early;
  ASSERT_TRUE(wait_for([&] { return any_status_contains(status, "figures:"); }, 3)) << "no figures on status";
  std::string figures;
  for (const auto& m : status.all())
    if (m.data.find("figures:") != std::string::npos) figures = m.data;
  double median = -1, p95 = -1;
  const auto at = figures.find("depth stamp -> command ");
  ASSERT_NE(at, std::string::npos) << figures;
  ASSERT_EQ(std::sscanf(figures.c_str() + at, "depth stamp -> command median %lf ms, p95 %lf ms", &median, &p95), 2)
      << figures;
  std::printf("storm: %d frames (%.0f Hz) and odometry at %.0f Hz for %.1f s; %s; %.0f commands/s; RSS %ld -> %ld kB\n",
              frames, frames / seconds, frames * 7 / seconds, seconds, figures.c_str(),
              commands_storm / (seconds - 2.0), rss_early, rss_late);
  EXPECT_LT(p95, 50.0) << "frames planned late: " << figures;
  EXPECT_GT(commands_storm / (seconds - 2.0), 40.0) << "the commands did not go on at 50 Hz";
  EXPECT_LT(rss_late - rss_early, 20 * 1024) << "the node's memory grew in the storm";
  EXPECT_TRUE(planner->alive());
}

}  // namespace
