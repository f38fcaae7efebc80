#pragma once
// The harness of the ROS tests (test_ros.cpp): child processes in their own process group, a free
// port of 127.0.0.1, roscore started and stopped as a test environment, an inbox per topic, the
// messages the nodes take.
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
#include "saga/core/process.hpp"
#include "saga/world/image_io.hpp"

namespace saga_ros_test {

using namespace std::chrono_literals;

// A child process in its own process group (roscore's rosmaster and rosout die with it):
// SIGINT when destroyed, SIGKILL after 5 s.
class Child {
 public:
  explicit Child(std::vector<std::string> argv, const std::string& log) {
    saga::SpawnOptions options;
    options.log = log;
    options.own_group = true;
    pid_ = saga::spawn_process(argv, options);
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

  pid_t pid() const { return pid_; }
  // Its resident memory in kB (/proc/PID/status VmRSS; 0 when it is not running).
  long rss_kb() const {
    std::ifstream f("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(f, line);)
      if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
    return 0;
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

inline int free_port() {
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

inline std::unique_ptr<Child> g_master;
inline int g_master_port = 0;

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
    g_master_port = port;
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
inline std::unique_ptr<Child> node(const std::string& exe, const std::string& ns, const std::string& name,
                            std::vector<std::string> params) {
  std::vector<std::string> argv{exe, "__ns:=" + ns, "__name:=" + name};
  for (auto& p : params) argv.push_back(p);
  return std::make_unique<Child>(argv, kWork + "/" + ns.substr(1) + "_" + name + ".log");
}

inline bool wait_for(const std::function<bool()>& done, double seconds) {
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

// The last `lines` lines of a node's log (ANSI colours removed), for a failure message that
// says how a flight ended without opening the file the CI machine keeps.
inline std::string log_tail(const std::string& path, size_t lines) {
  std::ifstream f(path);
  if (!f) return "(no log at " + path + ")";
  std::vector<std::string> all;
  for (std::string line; std::getline(f, line);) {
    std::string clean;
    for (size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '\x1b') {
        while (i < line.size() && line[i] != 'm') ++i;
        continue;
      }
      clean += line[i];
    }
    all.push_back(clean);
  }
  std::string out = path + ":\n";
  for (size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += "  " + all[i] + "\n";
  return out;
}

inline bool any_status_contains(Inbox<std_msgs::String>& s, const std::string& text) {
  for (const auto& m : s.all())
    if (m.data.find(text) != std::string::npos) return true;
  return false;
}

inline sensor_msgs::Image image_mm(const saga::world::DepthImage& d) {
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

inline nav_msgs::Odometry odometry(const saga::Vec3& p) {
  nav_msgs::Odometry o;
  o.header.frame_id = "world";
  o.pose.pose.position.x = p.x(), o.pose.pose.position.y = p.y(), o.pose.pose.position.z = p.z();
  o.pose.pose.orientation.w = 1.0;
  return o;
}

// The largest turn of the commands' yaw in excess of the rate limit (pi/2 rad/s) over any window
// of up to 1 s, with one control period of slack: 0 when the yaw keeps its limit.
inline double yaw_excess(const std::vector<quadrotor_msgs::PositionCommand>& c) {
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

// Flies the two nodes in namespace `ns` on pillar map 7 at 2 m/s (the sim node given `sim_extra`,
// the planner node `planner_extra`) until the simulator says how it ended, or 120 s; returns that
// ("" when it did not end).
inline std::string fly_map7(const std::string& ns, const std::vector<std::string>& sim_extra,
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
inline std::string flight_logs(const std::string& ns) {
  return log_tail(kWork + "/" + ns + "_sim.log", 3) + log_tail(kWork + "/" + ns + "_saga.log", 3);
}

// A planner node in namespace `ns` that the test feeds itself: pillar map 7, its start, the depth
// frame seen from there, and publishers of the node's odometry, goal and depth.
struct FedPlanner {
  FedPlanner(ros::NodeHandle& nh, const std::string& ns, const std::vector<std::string>& params)
      : world(saga::world::generate_pillars({}, 7)),
        start(world.spec().start),
        planner(node(SAGA_ROS_NODE, ns, "saga", params)),
        odom(nh.advertise<nav_msgs::Odometry>(ns + "/odom", 100)),
        goal(nh.advertise<geometry_msgs::PoseStamped>(ns + "/goal", 10, true)),
        depth(nh.advertise<sensor_msgs::Image>(ns + "/depth", 10)),
        log(kWork + ns + "_saga.log") {
    saga::Pose pose;
    pose.position = start;
    frame = image_mm(saga::world::DepthCamera().render(world, pose));
  }
  // Whether the node took every topic, and `also` held (the test's own), within 30 s.
  bool connected(const std::function<bool()>& also) {
    return wait_for([&] {
      return depth.getNumSubscribers() > 0 && odom.getNumSubscribers() > 0 && goal.getNumSubscribers() > 0 && also();
    }, 30);
  }
  void send_goal(const saga::Vec3& p) {
    geometry_msgs::PoseStamped g;
    g.pose.position.x = p.x(), g.pose.position.y = p.y(), g.pose.position.z = p.z();
    goal.publish(g);
  }

  saga::world::GeometricWorld world;
  saga::Vec3 start;
  sensor_msgs::Image frame;
  std::unique_ptr<Child> planner;
  ros::Publisher odom, goal, depth;
  std::string log;  // the node's
};

}  // namespace saga_ros_test
