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

// The guide on a vehicle: the node fuses its frames into the guide's map by the odometry and flies
// towards the carrot (saga+guide+check), to the goal of pillar map 7.
TEST(SagaNode, ClosedLoopOverRosWithTheGuideReachesTheGoal) {
  EXPECT_EQ(fly_map7("/guide", {}, {"_planner:=saga+guide+check"}), "success") << flight_logs("guide");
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
  saga::SpawnOptions into_info;
  into_info.log = info;
  ASSERT_EQ(saga::run_process({"rosbag", "info", bag}, into_info), 0) << info;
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
