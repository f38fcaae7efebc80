// saga_node and saga_sim_node against a real ROS master: roscore started by the test on a free
// port of 127.0.0.1 and stopped by it; each test runs its nodes in its own namespace.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <quadrotor_msgs/PositionCommand.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "saga/core/types.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"

namespace {

using namespace std::chrono_literals;

// A child process in its own process group (roscore's rosmaster and rosout die with it):
// SIGINT when destroyed, SIGKILL after 5 s.
class Child {
 public:
  explicit Child(std::vector<std::string> argv, const std::string& log) {
    std::fflush(stdout);  // or the child's freopen writes the parent's buffered output a second time
    std::fflush(stderr);
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      if (FILE* f = std::freopen(log.c_str(), "w", stdout)) (void)f;
      dup2(fileno(stdout), fileno(stderr));
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      execvp(args[0], args.data());
      std::_Exit(127);
    }
  }
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // The exit status once it has ended within `seconds`; -1 if it is still running.
  int exit_status(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 10); ++i) {
      int status = 0;
      if (pid_ > 0 && waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
      }
      std::this_thread::sleep_for(100ms);
    }
    return -1;
  }

  bool alive() const {
    if (pid_ <= 0) return false;
    return waitpid(pid_, nullptr, WNOHANG) == 0;
  }
  void stop() {
    if (pid_ <= 0) return;
    kill(-pid_, SIGINT);
    for (int i = 0; i < 50; ++i) {
      if (waitpid(pid_, nullptr, WNOHANG) != 0) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(100ms);
    }
    kill(-pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

const std::string kWork = SAGA_ROS_TEST_WORK;

std::unique_ptr<Child> g_master;

class RosMaster : public ::testing::Environment {
 public:
  void SetUp() override {
    std::filesystem::create_directories(kWork);
    const int port = free_port();
    const std::string uri = "http://127.0.0.1:" + std::to_string(port);
    setenv("ROS_MASTER_URI", uri.c_str(), 1);
    setenv("ROS_IP", "127.0.0.1", 1);
    setenv("ROS_HOME", kWork.c_str(), 1);
    setenv("ROS_LOG_DIR", (kWork + "/log").c_str(), 1);
    g_master = std::make_unique<Child>(std::vector<std::string>{"roscore", "-p", std::to_string(port)}, kWork + "/roscore.log");
    int argc = 1;
    char name[] = "test_ros";
    char* argv[] = {name, nullptr};
    ros::init(argc, argv, "test_ros", ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
    for (int i = 0; i < 200 && !ros::master::check(); ++i) std::this_thread::sleep_for(100ms);
    ASSERT_TRUE(ros::master::check()) << "roscore did not come up on " << uri << " (" << kWork << "/roscore.log)";
    spinner_ = std::make_unique<ros::AsyncSpinner>(2);
    spinner_->start();
  }
  void TearDown() override {
    spinner_.reset();
    ros::shutdown();
    g_master.reset();
  }

 private:
  std::unique_ptr<ros::AsyncSpinner> spinner_;
};

// A node of ros/ in namespace ns with private parameters "_key:=value".
std::unique_ptr<Child> node(const std::string& exe, const std::string& ns, const std::string& name,
                            std::vector<std::string> params) {
  std::vector<std::string> argv{exe, "__ns:=" + ns, "__name:=" + name};
  for (auto& p : params) argv.push_back(p);
  return std::make_unique<Child>(argv, kWork + "/" + ns.substr(1) + "_" + name + ".log");
}

bool wait_for(const std::function<bool()>& done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return done();
}

// Collects a topic's messages.
template <class M>
struct Inbox {
  Inbox(ros::NodeHandle& nh, const std::string& topic) {
    sub = nh.subscribe<M>(topic, 100, [this](const boost::shared_ptr<const M>& m) {
      std::lock_guard<std::mutex> lock(mutex);
      messages.push_back(*m);
      arrivals.push_back(std::chrono::steady_clock::now());
    });
  }
  size_t size() {
    std::lock_guard<std::mutex> lock(mutex);
    return messages.size();
  }
  std::vector<M> all() {
    std::lock_guard<std::mutex> lock(mutex);
    return messages;
  }
  std::mutex mutex;
  std::vector<M> messages;
  std::vector<std::chrono::steady_clock::time_point> arrivals;
  ros::Subscriber sub;
};

bool any_status_contains(Inbox<std_msgs::String>& s, const std::string& text) {
  for (const auto& m : s.all())
    if (m.data.find(text) != std::string::npos) return true;
  return false;
}

sensor_msgs::Image image_mm(const saga::world::DepthImage& d) {
  sensor_msgs::Image m;
  m.width = static_cast<std::uint32_t>(d.width);
  m.height = static_cast<std::uint32_t>(d.height);
  m.encoding = "16UC1";
  m.step = m.width * 2;
  m.data.resize(static_cast<size_t>(m.step) * m.height);
  for (size_t i = 0; i < d.depth.size(); ++i) {
    const std::uint16_t v = saga::world::DepthImage::is_hit(d.depth[i]) ? static_cast<std::uint16_t>(std::lround(d.depth[i] * 1000.0)) : 0;
    std::memcpy(&m.data[2 * i], &v, 2);
  }
  return m;
}

nav_msgs::Odometry odometry(const saga::Vec3& p) {
  nav_msgs::Odometry o;
  o.header.frame_id = "world";
  o.pose.pose.position.x = p.x(), o.pose.pose.position.y = p.y(), o.pose.pose.position.z = p.z();
  o.pose.pose.orientation.w = 1.0;
  return o;
}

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

// The sim node and the planner node fly pillar map 7 at 2 m/s through topics to the goal.
// Flies the two nodes in namespace `ns` on pillar map 7 at 2 m/s (the sim node given `sim_extra`)
// until the simulator says how it ended, or 120 s; returns that ("" when it did not end).
std::string fly_map7(const std::string& ns, const std::vector<std::string>& sim_extra) {
  ros::NodeHandle nh;
  Inbox<std_msgs::String> sim_status(nh, ns + "/sim_status");
  std::vector<std::string> params{"_seed:=7", "_max_speed:=2"};
  params.insert(params.end(), sim_extra.begin(), sim_extra.end());
  auto sim = node(SAGA_ROS_SIM_NODE, ns, "sim", params);
  auto planner = node(SAGA_ROS_NODE, ns, "saga", {"_max_speed:=2"});
  wait_for([&] {
    for (const auto& m : sim_status.all())
      if (m.data != "flying") return true;
    return false;
  }, 120);
  for (const auto& m : sim_status.all())
    if (m.data != "flying") return sim_status.all().back().data;
  return "";
}

TEST(SagaNode, ClosedLoopOverRosReachesTheGoalAt2mps) {
  ros::NodeHandle nh;
  Inbox<quadrotor_msgs::PositionCommand> commands(nh, "/loop/position_cmd");
  EXPECT_EQ(fly_map7("/loop", {}), "success") << "(" << kWork << "/loop_*.log)";
  const auto c = commands.all();
  EXPECT_GT(c.size(), 100u);
  EXPECT_LE(yaw_excess(c), 0.02) << "the yaw turned faster than its rate limit";
}

// The same flight with the sim node's odometry a visual-inertial estimator's (sensors.profile=vio:
// noise, a drifting bias, 10 ms late, the vehicle's controller flying on it), the planner node
// from its default start policy (reanchor): what the node's default was validated with.
TEST(SagaNode, ClosedLoopOverRosWithVioOdometryReachesTheGoal) {
  EXPECT_EQ(fly_map7("/vio", {"_set:=sensors.profile=vio"}), "success") << "(" << kWork << "/vio_*.log)";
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

// sim.launch (through scripts/roslaunch.sh) flies to the goal and records a bag that rosbag info
// reads, with the PositionCommand's MD5 in it.
TEST(SagaLaunch, SimLaunchFliesAndRecordsABag) {
  ros::NodeHandle nh;
  Inbox<std_msgs::String> sim_status(nh, "/launched/sim_status");
  const std::string bag = kWork + "/flight.bag";
  std::filesystem::remove(bag);
  setenv("BUILD", SAGA_ROS_TEST_BUILD, 1);
  auto launch = std::make_unique<Child>(
      std::vector<std::string>{SAGA_ROS_LAUNCH, "sim.launch", "ns:=launched", "speed:=4", "bag:=" + bag},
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
  ::testing::AddGlobalTestEnvironment(new RosMaster);
  return RUN_ALL_TESTS();
}
