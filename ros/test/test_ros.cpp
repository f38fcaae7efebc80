// saga_node and saga_sim_node against a real ROS master: roscore started by the test on a free
// port of 127.0.0.1 and stopped by it; each test runs its nodes in its own namespace.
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

TEST(RosMessages, PositionCommandHasTheMd5OfEgoAndFastPlannersControllers) {
  EXPECT_EQ(std::string(ros::message_traits::md5sum<quadrotor_msgs::PositionCommand>()),
            "4712f0609ca29a79af79a35ca3e3967a");
  EXPECT_EQ(std::string(ros::message_traits::datatype<quadrotor_msgs::PositionCommand>()), "quadrotor_msgs/PositionCommand");
}

// One frame, published by the test: the node's chosen trajectory (its path) equals the one
// `saga plan --as-flown` computes for the same depth PNG, state and goal; and with NED odometry
// and a NED goal the node's path is the same, converted back.
TEST(SagaNode, FirstPlanEqualsSagaPlanAsFlownInEnuAndNed) {
  using saga::Vec3;
  const saga::world::GeometricWorld w(saga::world::generate_pillars({}, 7));
  const Vec3 start = w.spec().start;
  const Vec3 goal = start + Vec3(12.0, 3.0, 0.5);
  saga::Pose pose;
  pose.position = start;
  const std::string png = kWork + "/frame.png";
  saga::world::write_depth_png_mm(saga::world::DepthCamera().render(w, pose), png);
  const saga::world::DepthImage depth = saga::world::read_depth_png_mm(png);

  // saga plan --as-flown on the same frame.
  const Vec3 g = goal - start;
  const std::string json_path = kWork + "/plan.json";
  const std::string cmd = std::string(SAGA_ROS_TEST_CLI) + " plan --model " + SAGA_ROS_TEST_MODELS + "/saga.pt --depth " +
                          png + " --goal " + std::to_string(g.x()) + "," + std::to_string(g.y()) + "," +
                          std::to_string(g.z()) + " --speed 4 --as-flown > " + json_path;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream jf(json_path);
  const nlohmann::json plan = nlohmann::json::parse(jf);
  ASSERT_EQ(plan["status"], "ok") << plan.dump();
  const double duration = plan["trajectory"]["duration_s"];
  const auto coeff = plan["trajectory"]["coefficients_increasing_powers"];
  const auto expected = [&](double tau) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      double s = 0, tp = 1;
      for (int m = 0; m < 6; ++m, tp *= tau) s += coeff[k][m].get<double>() * tp;
      p[k] = s;
    }
    return Vec3(start + p);
  };

  ros::NodeHandle nh;
  const saga::Mat3 C = Vec3(1, -1, -1).asDiagonal();
  for (const std::string frame : {"enu", "ned"}) {
    const std::string ns = "/asflown_" + frame;
    const bool ned = frame == "ned";
    Inbox<nav_msgs::Path> path(nh, ns + "/path");
    auto planner = node(SAGA_ROS_NODE, ns, "saga", {"_planner:=saga+check", "_max_speed:=4", "_world_frame:=" + frame});
    ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>(ns + "/odom", 10);
    ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>(ns + "/goal", 1, true);
    ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>(ns + "/depth", 1);
    ASSERT_TRUE(wait_for([&] { return depth_pub.getNumSubscribers() > 0 && odom_pub.getNumSubscribers() > 0 &&
                                      goal_pub.getNumSubscribers() > 0 && path.sub.getNumPublishers() > 0; }, 30))
        << "saga_node did not connect (" << kWork << ns << "_saga.log)";
    geometry_msgs::PoseStamped gm;
    const Vec3 gp = ned ? Vec3(C * goal) : goal;
    gm.pose.position.x = gp.x(), gm.pose.position.y = gp.y(), gm.pose.position.z = gp.z();
    goal_pub.publish(gm);
    // Identity attitude in both: FLU in ENU is FRD in NED after C R C = R.
    const nav_msgs::Odometry o = odometry(ned ? Vec3(C * start) : start);
    for (int i = 0; i < 20; ++i) {
      odom_pub.publish(o);
      std::this_thread::sleep_for(10ms);
    }
    for (int i = 0; i < 20 && path.size() == 0; ++i) {
      odom_pub.publish(o);
      depth_pub.publish(image_mm(depth));  // until the node has planned once
      std::this_thread::sleep_for(100ms);
    }
    ASSERT_TRUE(wait_for([&] { return path.size() > 0; }, 5)) << frame << ": no path";
    const nav_msgs::Path p = path.all().front();
    ASSERT_EQ(p.poses.size(), 31u);
    double worst = 0;
    for (size_t k = 0; k < p.poses.size(); ++k) {
      const auto& q = p.poses[k].pose.position;
      Vec3 got(q.x, q.y, q.z);
      if (ned) got = C * got;
      worst = std::max(worst, (got - expected(duration * static_cast<double>(k) / 30.0)).norm());
    }
    std::printf("%s: the node's path against saga plan --as-flown: %.3g m at most over %zu samples\n", frame.c_str(), worst,
                p.poses.size());
    EXPECT_LT(worst, 1e-5) << frame << ": the node's path differs from saga plan --as-flown by " << worst << " m";
    EXPECT_TRUE(planner->alive());
  }
}

// The largest turn of the commands' yaw in excess of the rate limit (pi/2 rad/s) over any window
// of up to 1 s, with one control period of slack: 0 when the yaw keeps its limit.
double yaw_excess(const std::vector<quadrotor_msgs::PositionCommand>& c) {
  double worst = 0.0;
  for (size_t i = 0; i < c.size(); ++i) {
    double turned = 0.0;
    for (size_t j = i + 1; j < c.size() && (c[j].header.stamp - c[i].header.stamp).toSec() < 1.0; ++j) {
      turned += std::remainder(c[j].yaw - c[j - 1].yaw, 2 * M_PI);
      worst = std::max(worst, std::abs(turned) - 0.5 * M_PI * ((c[j].header.stamp - c[i].header.stamp).toSec() + 0.02));
    }
  }
  return worst;
}

// A goal behind the vehicle: the yaw turns towards it at its rate limit, and no faster, with
// depth frames at 30 Hz between the 50 Hz control ticks (the command sent right after each plan
// once stepped the yaw too, turning it up to 1.6x the limit).
TEST(SagaNode, YawTurnsTowardsAGoalBehindNoFasterThanItsLimit) {
  using saga::Vec3;
  const saga::world::GeometricWorld w(saga::world::generate_pillars({}, 7));
  const Vec3 start = w.spec().start;
  saga::Pose pose;
  pose.position = start;
  const sensor_msgs::Image frame = image_mm(saga::world::DepthCamera().render(w, pose));
  ros::NodeHandle nh;
  Inbox<quadrotor_msgs::PositionCommand> commands(nh, "/turn/position_cmd");
  auto planner = node(SAGA_ROS_NODE, "/turn", "saga", {});
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("/turn/odom", 10);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/turn/goal", 1, true);
  ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>("/turn/depth", 1);
  ASSERT_TRUE(wait_for([&] { return depth_pub.getNumSubscribers() > 0 && odom_pub.getNumSubscribers() > 0 &&
                                    goal_pub.getNumSubscribers() > 0 && commands.sub.getNumPublishers() > 0; }, 30));
  geometry_msgs::PoseStamped g;
  g.pose.position.x = start.x() - 20.0, g.pose.position.y = start.y() + 2.0, g.pose.position.z = start.z();
  goal_pub.publish(g);
  const nav_msgs::Odometry o = odometry(start);
  for (int k = 0; k < 150; ++k) {  // 1.5 s: odometry at 100 Hz, depth at ~33 Hz
    odom_pub.publish(o);
    if (k % 3 == 0) depth_pub.publish(frame);
    std::this_thread::sleep_for(10ms);
  }
  const auto c = commands.all();
  ASSERT_GT(c.size(), 40u);
  const double turned = std::abs(std::remainder(c.back().yaw - c.front().yaw, 2 * M_PI));
  EXPECT_GT(turned, 0.5) << "the yaw did not turn towards the goal behind";
  const double excess = yaw_excess(c);
  std::printf("yaw turned %.2f rad; at most %.3f rad beyond the rate limit\n", turned, excess);
  EXPECT_LE(excess, 0.02) << "the yaw turned faster than its rate limit";
}

// Stamps a vehicle may send: odometry stamped 100 s in the future and depth frames stamped out of
// order (each 0.5 s before the one before it). The node keeps time by arrival, so it plans on
// them as on any, and its stale-odometry failsafe still brakes within 0.3 s of the last odometry
// (a failsafe that trusted the stamps would wait 100 s).
TEST(SagaNode, StampsInTheFutureOrOutOfOrderDoNotDefeatTheFailsafes) {
  using saga::Vec3;
  const saga::world::GeometricWorld w(saga::world::generate_pillars({}, 7));
  const Vec3 start = w.spec().start;
  saga::Pose pose;
  pose.position = start;
  sensor_msgs::Image frame = image_mm(saga::world::DepthCamera().render(w, pose));
  ros::NodeHandle nh;
  Inbox<std_msgs::String> status(nh, "/stamps/status");
  auto planner = node(SAGA_ROS_NODE, "/stamps", "saga", {"_max_speed:=2"});
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("/stamps/odom", 10);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/stamps/goal", 1, true);
  ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>("/stamps/depth", 1);
  ASSERT_TRUE(wait_for([&] { return depth_pub.getNumSubscribers() > 0 && odom_pub.getNumSubscribers() > 0 &&
                                    goal_pub.getNumSubscribers() > 0 && status.sub.getNumPublishers() > 0; }, 30))
      << "saga_node did not connect (" << kWork << "/stamps_saga.log)";
  geometry_msgs::PoseStamped g;
  g.pose.position.x = start.x() + 10.0, g.pose.position.y = start.y(), g.pose.position.z = start.z();
  goal_pub.publish(g);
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
  const saga::world::GeometricWorld w(saga::world::generate_pillars({}, 7));
  const Vec3 start = w.spec().start;
  saga::Pose pose;
  pose.position = start;
  sensor_msgs::Image frame = image_mm(saga::world::DepthCamera().render(w, pose));
  ros::NodeHandle nh;
  ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::param::set("/use_sim_time", true);  // read by the node at its start only
  Inbox<std_msgs::String> status(nh, "/jump/status");
  Inbox<quadrotor_msgs::PositionCommand> commands(nh, "/jump/position_cmd");
  auto planner = node(SAGA_ROS_NODE, "/jump", "saga", {"_max_speed:=2"});
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("/jump/odom", 10);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/jump/goal", 1, true);
  ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>("/jump/depth", 1);
  const bool connected = wait_for([&] {
    return depth_pub.getNumSubscribers() > 0 && odom_pub.getNumSubscribers() > 0 && goal_pub.getNumSubscribers() > 0 &&
           clock_pub.getNumSubscribers() > 0 && status.sub.getNumPublishers() > 0;
  }, 30);
  ros::param::del("/use_sim_time");
  ASSERT_TRUE(connected) << "saga_node did not connect (" << kWork << "/jump_saga.log)";
  geometry_msgs::PoseStamped g;
  g.pose.position.x = start.x() + 10.0, g.pose.position.y = start.y(), g.pose.position.z = start.z();
  goal_pub.publish(g);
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
  const saga::world::GeometricWorld w(saga::world::generate_pillars({}, 7));
  const Vec3 start = w.spec().start;
  saga::Pose pose;
  pose.position = start;
  sensor_msgs::Image frame = image_mm(saga::world::DepthCamera().render(w, pose));
  ros::NodeHandle nh;
  Inbox<std_msgs::String> status(nh, "/goals/status");
  Inbox<quadrotor_msgs::PositionCommand> commands(nh, "/goals/position_cmd");
  auto planner = node(SAGA_ROS_NODE, "/goals", "saga", {"_max_speed:=2"});
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("/goals/odom", 10);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/goals/goal", 10);
  ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>("/goals/depth", 1);
  ASSERT_TRUE(wait_for([&] { return depth_pub.getNumSubscribers() > 0 && odom_pub.getNumSubscribers() > 0 &&
                                    goal_pub.getNumSubscribers() > 0 && commands.sub.getNumPublishers() > 0; }, 30))
      << "saga_node did not connect (" << kWork << "/goals_saga.log)";
  const Vec3 goals[] = {{10, 8, 0}, {10, -8, 0.5}, {-12, 0, 0}, {3, 0, 2}};
  nav_msgs::Odometry o = odometry(start);
  for (int k = 0; k < 300; ++k) {  // 3 s: odometry at 100 Hz, a depth frame and a new goal at ~33 Hz
    o.header.stamp = ros::Time::now();
    odom_pub.publish(o);
    if (k % 3 == 0) {
      const Vec3 gp = start + goals[(k / 3) % 4];
      geometry_msgs::PoseStamped g;
      g.pose.position.x = gp.x(), g.pose.position.y = gp.y(), g.pose.position.z = gp.z();
      goal_pub.publish(g);
      depth_pub.publish(frame);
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
  const saga::world::GeometricWorld w(saga::world::generate_pillars({}, 7));
  const Vec3 start = w.spec().start;
  saga::Pose pose;
  pose.position = start;
  sensor_msgs::Image frame = image_mm(saga::world::DepthCamera().render(w, pose));
  ros::NodeHandle nh;
  Inbox<std_msgs::String> status(nh, "/storm/status");
  Inbox<quadrotor_msgs::PositionCommand> commands(nh, "/storm/position_cmd");
  auto planner = node(SAGA_ROS_NODE, "/storm", "saga", {"_max_speed:=2"});
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("/storm/odom", 100);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/storm/goal", 1, true);
  ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>("/storm/depth", 10);
  ASSERT_TRUE(wait_for([&] { return depth_pub.getNumSubscribers() > 0 && odom_pub.getNumSubscribers() > 0 &&
                                    goal_pub.getNumSubscribers() > 0 && commands.sub.getNumPublishers() > 0; }, 30))
      << "saga_node did not connect (" << kWork << "/storm_saga.log)";
  geometry_msgs::PoseStamped g;
  g.pose.position.x = start.x() + 10.0, g.pose.position.y = start.y(), g.pose.position.z = start.z();
  goal_pub.publish(g);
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

// Flies the two nodes in namespace `ns` on pillar map 7 at 2 m/s (the sim node given `sim_extra`,
// the planner node `planner_extra`) until the simulator says how it ended, or 120 s; returns that
// ("" when it did not end).
std::string fly_map7(const std::string& ns, const std::vector<std::string>& sim_extra,
                     const std::vector<std::string>& planner_extra = {}) {
  ros::NodeHandle nh;
  Inbox<std_msgs::String> sim_status(nh, ns + "/sim_status");
  std::vector<std::string> params{"_seed:=7", "_max_speed:=2"};
  params.insert(params.end(), sim_extra.begin(), sim_extra.end());
  std::vector<std::string> planner_params{"_max_speed:=2"};
  planner_params.insert(planner_params.end(), planner_extra.begin(), planner_extra.end());
  auto sim = node(SAGA_ROS_SIM_NODE, ns, "sim", params);
  auto planner = node(SAGA_ROS_NODE, ns, "saga", planner_params);
  wait_for([&] {
    for (const auto& m : sim_status.all())
      if (m.data != "flying") return true;
    return false;
  }, 120);
  for (const auto& m : sim_status.all())
    if (m.data != "flying") return sim_status.all().back().data;
  return "";
}

// How a flight of namespace `ns` ended and what the planner measured, for a failure message.
std::string flight_logs(const std::string& ns) {
  return log_tail(kWork + "/" + ns + "_sim.log", 3) + log_tail(kWork + "/" + ns + "_saga.log", 3);
}

// Pillar map 7 at 2 m/s (as the next test) with the sim node's odometry a visual-inertial
// estimator's (sensors.profile=vio: noise, a drifting bias, 10 ms late, the vehicle's controller
// flying on it), the planner node
// from its default start policy (reanchor), choosing with the depth check (saga+check). Plain
// saga is not asked to: it collides on this map under VIO noise on some noise draws (offline,
// `saga eval --seed 7 --episodes 1 --set sensors.profile=vio`: noise seed 24 of 0-29, at
// t = 37.3 s), and over ROS the commands reach the simulator on the wall clock, so one noise
// draw flies another path each run: CI once flew a colliding one.
TEST(SagaNode, ClosedLoopOverRosWithVioOdometryReachesTheGoal) {
  EXPECT_EQ(fly_map7("/vio", {"_set:=sensors.profile=vio"}, {"_planner:=saga+check"}), "success") << flight_logs("vio");
}

// The sim node and the planner node fly pillar map 7 at 2 m/s through topics to the goal, the
// yaw within its rate limit, the planner choosing with the depth check (saga+check): plain saga,
// which passes there offline on every frame timing tried, collided over ROS once in 5 runs here at
// x = 25 m, t = 38.6 s, on the wall clock's timing of its commands (the test is of the nodes, not
// of the network's margin). On the way the master is killed and started again on its port: ROS 1
// topics run peer to peer once connected, so the commands keep coming while it is down and the
// flight ends at the goal.
TEST(SagaNode, ClosedLoopOverRosReachesTheGoalAt2mpsThroughAMasterRestart) {
  ros::NodeHandle nh;
  Inbox<std_msgs::String> sim_status(nh, "/restart/sim_status");
  Inbox<quadrotor_msgs::PositionCommand> commands(nh, "/restart/position_cmd");
  auto sim = node(SAGA_ROS_SIM_NODE, "/restart", "sim", {"_seed:=7", "_max_speed:=2"});
  auto planner = node(SAGA_ROS_NODE, "/restart", "saga", {"_max_speed:=2", "_planner:=saga+check"});
  ASSERT_TRUE(wait_for([&] { return commands.size() > 250; }, 60)) << flight_logs("restart");  // ~5 s flown
  g_master.reset();  // roscore and rosout stop
  const size_t before = commands.size();
  std::this_thread::sleep_for(3s);
  const size_t during = commands.size() - before;
  g_master = std::make_unique<Child>(std::vector<std::string>{"roscore", "-p", std::to_string(g_master_port)},
                                     kWork + "/roscore_restarted.log");
  ASSERT_TRUE(wait_for([] { return ros::master::check(); }, 30)) << "roscore did not come back";
  std::printf("master down for 3 s mid-flight: %zu commands arrived meanwhile\n", during);
  EXPECT_GT(during, 100u) << "the commands stopped with the master";
  wait_for([&] {
    for (const auto& m : sim_status.all())
      if (m.data != "flying") return true;
    return false;
  }, 120);
  const auto s = sim_status.all();
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.back().data, "success") << flight_logs("restart");
  EXPECT_LE(yaw_excess(commands.all()), 0.02) << "the yaw turned faster than its rate limit";
  EXPECT_TRUE(planner->alive());
  EXPECT_TRUE(sim->alive());
}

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

// Failsafes: a camera that stops makes the node brake within 0.3 s of its last frame; images of
// the wrong size or encoding and NaN odometry are refused by name, and the node keeps running.
TEST(SagaNode, FailsafesBrakeOnStaleDepthAndRefuseBadInput) {
  ros::NodeHandle nh;
  Inbox<std_msgs::String> status(nh, "/fail/status");
  Inbox<sensor_msgs::Image> frames(nh, "/fail/depth");
  Inbox<quadrotor_msgs::PositionCommand> commands(nh, "/fail/position_cmd");
  auto sim = node(SAGA_ROS_SIM_NODE, "/fail", "sim", {"_seed:=7", "_max_speed:=2", "_drop_depth_after_s:=4"});
  auto planner = node(SAGA_ROS_NODE, "/fail", "saga", {"_max_speed:=2"});
  ASSERT_TRUE(wait_for([&] { return any_status_contains(status, "braking: depth"); }, 30))
      << "no brake after the camera stopped (" << kWork << "/fail_saga.log)";
  std::chrono::steady_clock::time_point last_frame, brake;
  {
    std::lock_guard<std::mutex> lock(frames.mutex);
    ASSERT_FALSE(frames.arrivals.empty());
    last_frame = frames.arrivals.back();
  }
  {
    std::lock_guard<std::mutex> lock(status.mutex);
    for (size_t i = 0; i < status.messages.size(); ++i)
      if (status.messages[i].data.find("braking: depth") != std::string::npos) {
        brake = status.arrivals[i];
        break;
      }
  }
  const double gap = std::chrono::duration<double>(brake - last_frame).count();
  std::printf("braked %.3f s after the last depth frame\n", gap);
  EXPECT_LT(gap, 0.3) << "braked " << gap << " s after the last depth frame";
  EXPECT_GT(gap, 0.0);
  // The commands come to rest.
  ASSERT_TRUE(wait_for([&] {
    const auto c = commands.all();
    if (c.empty()) return false;
    const auto& v = c.back().velocity;
    return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z) < 1e-3;
  }, 5)) << "the brake did not come to rest";

  ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>("/fail/depth", 1);
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("/fail/odom", 10);
  ASSERT_TRUE(wait_for([&] { return depth_pub.getNumSubscribers() > 0 && odom_pub.getNumSubscribers() > 0; }, 10));
  sensor_msgs::Image big;
  big.width = 320, big.height = 240, big.encoding = "32FC1", big.step = 320 * 4;
  big.data.assign(static_cast<size_t>(big.step) * big.height, 0);
  sensor_msgs::Image mono = big;
  mono.width = 160, mono.height = 96, mono.encoding = "8UC1", mono.step = 160;
  mono.data.assign(160 * 96, 7);
  nav_msgs::Odometry bad = odometry(saga::Vec3(0, 0, 1));
  bad.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 5; ++i) {
    depth_pub.publish(big);
    std::this_thread::sleep_for(50ms);
    depth_pub.publish(mono);
    std::this_thread::sleep_for(50ms);
    odom_pub.publish(bad);
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(wait_for([&] { return any_status_contains(status, "320x240"); }, 5));
  EXPECT_TRUE(wait_for([&] { return any_status_contains(status, "'8UC1'"); }, 5));
  EXPECT_TRUE(wait_for([&] { return any_status_contains(status, "odometry refused"); }, 5));
  const size_t before = commands.size();
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(planner->alive());
  EXPECT_GT(commands.size(), before + 10) << "the node stopped commanding after bad input";
}

// A planner that ranks by the true map cannot fly a vehicle, and a ~set of an unknown section is
// a typo: the node says so and exits 2.
TEST(SagaNode, RefusesPlannersThatNeedTheTrueMap) {
  auto planner = node(SAGA_ROS_NODE, "/oracle", "saga", {"_planner:=saga+oracle"});
  EXPECT_EQ(planner->exit_status(20), 2);
  std::ifstream f(kWork + "/oracle_saga.log");
  const std::string log((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(log.find("true map"), std::string::npos) << log;
  // ~set is checked as saga's --set: an unknown section is an error naming it.
  auto typo = node(SAGA_ROS_NODE, "/typo", "saga", {"_set:=[nosuchsection.key=1]"});
  EXPECT_EQ(typo->exit_status(20), 2);
  std::ifstream t(kWork + "/typo_saga.log");
  const std::string typo_log((std::istreambuf_iterator<char>(t)), std::istreambuf_iterator<char>());
  EXPECT_NE(typo_log.find("nosuchsection"), std::string::npos) << typo_log;
}

// sim.launch (through scripts/roslaunch.sh) flies to the goal (saga+check, as the flights above)
// and records a bag that rosbag info reads, with the PositionCommand's MD5 in it.
TEST(SagaLaunch, SimLaunchFliesAndRecordsABag) {
  ros::NodeHandle nh;
  Inbox<std_msgs::String> sim_status(nh, "/launched/sim_status");
  const std::string bag = kWork + "/flight.bag";
  std::filesystem::remove(bag);
  setenv("BUILD", SAGA_ROS_TEST_BUILD, 1);
  auto launch = std::make_unique<Child>(
      std::vector<std::string>{SAGA_ROS_LAUNCH, "sim.launch", "ns:=launched", "speed:=4", "planner:=saga+check", "bag:=" + bag},
      kWork + "/launch.log");
  const bool ended = wait_for([&] {
    for (const auto& m : sim_status.all())
      if (m.data != "flying") return true;
    return false;
  }, 120);
  ASSERT_TRUE(ended) << kWork << "/launch.log";
  EXPECT_EQ(sim_status.all().back().data, "success");
  launch->stop();  // roslaunch stops the nodes with SIGINT: rosbag closes the bag
  ASSERT_TRUE(std::filesystem::exists(bag)) << kWork << "/launch.log";
  const std::string info = kWork + "/bag_info.txt";
  ASSERT_EQ(std::system(("rosbag info " + bag + " > " + info + " 2>&1").c_str()), 0);
  std::ifstream f(info);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("quadrotor_msgs/PositionCommand [4712f0609ca29a79af79a35ca3e3967a]"), std::string::npos) << text;
  for (const char* topic : {"depth", "odom", "position_cmd", "path", "candidates"})
    EXPECT_NE(text.find(topic), std::string::npos) << topic << " not in the bag:\n" << text;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new saga_ros_test::RosMaster);
  return RUN_ALL_TESTS();
}
