// saga_sim_node: saga's simulator over ROS 1, so that a whole flight runs through topics.
//
// A seeded map (~generator, ~seed; or ~map, a map file), the quadrotor under the SO3 controller
// (or ~ideal tracking), stepped in real time at ~sim_rate_hz.
// Publishes  depth (sensor_msgs/Image, ~depth_encoding 32FC1 in m or 16UC1 in mm) at
//            episode.camera_rate_hz from the depth camera (section camera, occlusion-correct),
//            odom (nav_msgs/Odometry) at sensors.vio.rate_hz, in ~world_frame (enu, nwu, ned;
//            twist in the world frame),
//            goal (geometry_msgs/PoseStamped, latched: the map's goal) unless ~publish_goal is false,
//            obstacles (visualization_msgs/MarkerArray, latched: the map, for RViz),
//            sim_status (std_msgs/String, latched: "flying", then success / collision / left_map /
//            timeout as saga eval names them; the simulation runs on after it).
// ~max_speed sets the timeout as saga eval does (episode.max_speed_mps); ~drop_depth_after_s
// stops the camera at that time, a sensor failure for the planner's failsafe. The sensors
// section (~sensors/profile: ideal, d435, vio, latency, real) applies as in saga eval: the stereo
// model on the depth, the VIO errors on the odometry (and the controller flying on it), the frames
// published late or dropped (the commands' own delay is the transport's).
// Subscribes position_cmd (quadrotor_msgs/PositionCommand): the reference the controller tracks;
//            before the first one it hovers at the map's start.
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <quadrotor_msgs/PositionCommand.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>

#include "saga/core/config.hpp"
#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/sim/simulator.hpp"
#include "saga/sim/episode.hpp"
#include "saga/sim/quadrotor.hpp"
#include "saga/sim/vehicle.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/map_io.hpp"
#include "node_common.hpp"
#include "saga_ros/frames.hpp"

namespace {

using namespace saga;

class SimNode {
 public:
  SimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    std::string generator, map_path, world_frame;
    int seed = 7;
    bool ideal = false, publish_goal = true;
    pnh.param<std::string>("generator", generator, "pillars");
    pnh.param<std::string>("map", map_path, "");
    pnh.param("seed", seed, seed);
    pnh.param("ideal", ideal, ideal);
    pnh.param("publish_goal", publish_goal, publish_goal);
    pnh.param<std::string>("world_frame", world_frame, "enu");
    pnh.param<std::string>("frame_id", frame_id_, "world");
    pnh.param<std::string>("depth_encoding", encoding_, "32FC1");
    pnh.param("sim_rate_hz", sim_rate_hz_, 200.0);
    pnh.param("drop_depth_after_s", drop_depth_after_s_, -1.0);
    if (encoding_ != "32FC1" && encoding_ != "16UC1") throw error("~depth_encoding must be 32FC1 or 16UC1, got '", encoding_, "'");
    if (!(sim_rate_hz_ >= 50.0 && sim_rate_hz_ <= 2000.0)) throw error("~sim_rate_hz must be in [50, 2000], got ", sim_rate_hz_);
    if (seed < 0) throw error("~seed must be >= 0, got ", seed);
    const Config config = ros_bridge::config_from_parameters(pnh);
    const sim::Simulator simulator(config);  // the episode, camera, vehicle and controller, as saga eval reads them
    double speed = simulator.config().episode.max_speed_mps;
    pnh.param("max_speed", speed, speed);  // the flight's speed: sets the timeout
    episode_ = simulator.episode_at(speed);
    world::CameraConfig cam = simulator.config().camera;
    if (episode_.depth_noise) cam.noise.enabled = true;
    if (episode_.stereo_depth) cam.stereo.enabled = true;  // sensors.profile d435 / real
    sensed_depth_ = cam.noise.enabled || cam.stereo.enabled;
    camera_ = std::make_unique<world::DepthCamera>(cam);
    world_ = std::make_unique<world::GeometricWorld>(
        map_path.empty() ? world::generate_map(generator, config, static_cast<std::uint64_t>(seed)) : world::load_map(map_path));
    convention_ = ros_bridge::parse_world_convention(world_frame);
    C_ = ros_bridge::axes_to_saga(convention_);
    const world::MapSpec& map = world_->spec();
    const Vec3 route = map.goal - map.start;
    const double yaw0 = std::atan2(route.y(), route.x());
    depth_rng_ = Rng(derive_seed(episode_.noise_seed, 1));
    frames_ = std::make_unique<sim::FrameQueue>(episode_.latency, derive_seed(episode_.noise_seed, 3));
    vehicle_ = std::make_unique<sim::SimulatedVehicle>(
        ideal, simulator.config().vehicle, simulator.config().gains,
        episode_.odometry,
        derive_seed(episode_.noise_seed, 2), map.start, yaw0);
    hold_.position = map.start;
    hold_.yaw_rad = yaw0;
    region_ = map.bounds.expanded(episode_.map_margin_m);
    timeout_s_ = episode_.timeout_factor * route.norm() / episode_.max_speed_mps + episode_.timeout_extra_s;

    depth_pub_ = nh.advertise<sensor_msgs::Image>("depth", 2);
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    goal_pub_ = nh.advertise<geometry_msgs::PoseStamped>("goal", 1, /*latch=*/true);
    status_pub_ = nh.advertise<std_msgs::String>("sim_status", 1, /*latch=*/true);
    cmd_sub_ = nh.subscribe("position_cmd", 10, &SimNode::on_command, this, ros::TransportHints().tcpNoDelay());
    if (publish_goal) {
      geometry_msgs::PoseStamped g;
      g.header.stamp = ros::Time::now();
      g.header.frame_id = frame_id_;
      ros_bridge::set_xyz(g.pose.position, C_ * map.goal);
      g.pose.orientation.w = 1.0;
      goal_pub_.publish(g);
    }
    obstacles_pub_ = nh.advertise<visualization_msgs::MarkerArray>("obstacles", 1, /*latch=*/true);
    publish_obstacles();
    status("flying");
    t0_ = ros::WallTime::now();
    step_ = nh.createWallTimer(ros::WallDuration(1.0 / sim_rate_hz_), &SimNode::on_step, this);
    ROS_INFO_STREAM("saga_sim_node: map " << (map_path.empty() ? generator + " seed " + std::to_string(seed) : map_path)
                                          << ", start (" << map.start.transpose() << "), goal (" << map.goal.transpose() << ")");
  }

  ~SimNode() {
    std::printf("saga_sim_node: published %ld depth frames (%ld with a subscriber) and %ld odometry messages (%ld) in "
                "%.1f s\n", depth_sent_, depth_sent_subscribed_, odom_sent_, odom_sent_subscribed_, sim_t_);
  }

 private:
  void status(const std::string& s) {
    std_msgs::String m;
    m.data = s;
    status_pub_.publish(m);
  }

  void on_command(const quadrotor_msgs::PositionCommandConstPtr& m) {
    const Vec3 p(m->position.x, m->position.y, m->position.z), v(m->velocity.x, m->velocity.y, m->velocity.z),
        a(m->acceleration.x, m->acceleration.y, m->acceleration.z);
    if (!p.allFinite() || !v.allFinite() || !a.allFinite() || !std::isfinite(m->yaw)) {
      ROS_ERROR_THROTTLE(1.0, "saga_sim_node: position_cmd refused: not finite");
      return;
    }
    TrackingCommand c;
    c.position = C_ * p;
    c.velocity = C_ * v;
    c.acceleration = C_ * a;
    c.yaw_rad = convention_ == ros_bridge::WorldConvention::kNed ? -m->yaw : m->yaw;
    command_ = c;
  }

  // Steps the simulation up to the wall-clock time since the start (at most 50 steps a call).
  void on_step(const ros::WallTimerEvent&) {
    const double dt = 1.0 / sim_rate_hz_;
    const double target = (ros::WallTime::now() - t0_).toSec();
    for (int k = 0; k < 50 && sim_t_ + dt <= target; ++k) step(dt);
  }

  void step(double dt) {
    const double t = sim_t_;
    const TrackingCommand ref = command_ ? *command_ : hold_;
    const Vec3 p = vehicle_->position();
    const Mat3 R = vehicle_->attitude();
    if (t >= next_frame_s_ && (drop_depth_after_s_ < 0 || t < drop_depth_after_s_)) {
      next_frame_s_ += 1.0 / episode_.camera_rate_hz;
      // Exposed now; published once its delay has passed (the sensors' latency part), or never.
      frames_->expose(t, camera_->render(*world_, pose_of(p, R), sensed_depth_ ? &depth_rng_ : nullptr));
    }
    while (const auto f = frames_->arrived(t)) publish_depth(f->second);
    if (t >= next_odom_s_) {
      next_odom_s_ += 1.0 / episode_.odometry.rate_hz;
      publish_odom(R);
    }
    // The outcome is decided once, as saga eval decides it; the simulation goes on after it (the
    // vehicle hovers where the planner holds it, or rests where it collided), so that the
    // planner's odometry and depth never stop with the flight.
    if (!done_) {
      if ((p - world_->spec().goal).norm() <= episode_.goal_radius_m) finish("success");
      else if (!region_.contains(p)) finish("left_map");
      else if (t >= timeout_s_) finish("timeout");
    }
    if (!collided_ &&
        vehicle_->advance([&ref](double) { return ref; }, t, dt, ref.yaw_rad, *world_, episode_.collision_distance_m)) {
      collided_ = true;
      if (!done_) finish("collision");
    }
    sim_t_ += dt;
  }

  void finish(const std::string& outcome) {
    done_ = true;
    status(outcome);
    ROS_INFO_STREAM("saga_sim_node: " << outcome << " at t = " << sim_t_ << " s, position ("
                                      << vehicle_->position().transpose() << ")");
  }

  // The map's pillars and boxes for RViz (rings as their centre), latched.
  void publish_obstacles() {
    visualization_msgs::MarkerArray a;
    int id = 0;
    for (const world::Obstacle& o : world_->spec().obstacles) {
      visualization_msgs::Marker m;
      m.header.frame_id = frame_id_;
      m.header.stamp = ros::Time::now();
      m.ns = "obstacles";
      m.id = id++;
      m.action = visualization_msgs::Marker::ADD;
      m.color.r = 0.55f, m.color.g = 0.55f, m.color.b = 0.6f, m.color.a = 0.9f;
      Vec3 c;
      Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
      if (const auto* cyl = std::get_if<world::Cylinder>(&o)) {
        m.type = visualization_msgs::Marker::CYLINDER;
        const Vec3 axis = cyl->top - cyl->base;
        c = 0.5 * (cyl->base + cyl->top);
        q = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis);
        m.scale.x = m.scale.y = 2 * cyl->radius;
        m.scale.z = axis.norm();
      } else if (const auto* box = std::get_if<world::Box>(&o)) {
        m.type = visualization_msgs::Marker::CUBE;
        c = box->center;
        q = Eigen::AngleAxisd(box->yaw_rad, Vec3::UnitZ());
        ros_bridge::set_xyz(m.scale, 2 * box->half_extent);
      } else {
        const auto& ring = std::get<world::Ring>(o);
        m.type = visualization_msgs::Marker::SPHERE;
        c = ring.center;
        m.scale.x = m.scale.y = m.scale.z = 2 * ring.tube_radius;
      }
      ros_bridge::set_xyz(m.pose.position, C_ * c);
      ros_bridge::set_quaternion(m.pose.orientation, Eigen::Quaterniond(Mat3(C_ * q.toRotationMatrix() * C_)));
      a.markers.push_back(m);
    }
    obstacles_pub_.publish(a);
  }

  void publish_depth(const world::DepthImage& d) {
    sensor_msgs::Image m;
    m.header.stamp = ros::Time::now();
    m.header.frame_id = "camera";
    m.width = static_cast<std::uint32_t>(d.width);
    m.height = static_cast<std::uint32_t>(d.height);
    m.encoding = encoding_;
    m.is_bigendian = 0;
    const bool mm = encoding_ == "16UC1";
    m.step = m.width * (mm ? 2 : 4);
    m.data.resize(static_cast<size_t>(m.step) * m.height);
    for (size_t i = 0; i < d.depth.size(); ++i) {
      const float z = d.depth[i];
      if (mm) {
        const std::uint16_t v = world::DepthImage::is_hit(z) ? static_cast<std::uint16_t>(std::lround(std::min(z * 1000.0f, 65535.0f))) : 0;
        std::memcpy(&m.data[2 * i], &v, 2);
      } else {
        const float v = world::DepthImage::is_hit(z) ? z : std::numeric_limits<float>::quiet_NaN();
        std::memcpy(&m.data[4 * i], &v, 4);
      }
    }
    depth_pub_.publish(m);
    ++depth_sent_;
    if (depth_pub_.getNumSubscribers() > 0) ++depth_sent_subscribed_;
  }

  void publish_odom(const Mat3& R) {
    const plan::VehicleState& o = vehicle_->odometry();
    nav_msgs::Odometry m;
    m.header.stamp = ros::Time::now();
    m.header.frame_id = frame_id_;
    m.child_frame_id = "body";
    ros_bridge::set_xyz(m.pose.pose.position, C_ * o.position);
    ros_bridge::set_quaternion(m.pose.pose.orientation, Eigen::Quaterniond(Mat3(C_ * R * C_)));
    ros_bridge::set_xyz(m.twist.twist.linear, C_ * o.velocity);
    odom_pub_.publish(m);
    ++odom_sent_;
    if (odom_pub_.getNumSubscribers() > 0) ++odom_sent_subscribed_;
  }

  ros::Publisher depth_pub_, odom_pub_, goal_pub_, status_pub_, obstacles_pub_;
  ros::Subscriber cmd_sub_;
  ros::WallTimer step_;
  sim::EpisodeConfig episode_;
  std::unique_ptr<world::DepthCamera> camera_;
  bool sensed_depth_ = false;  // the camera's noise or stereo model on every frame
  Rng depth_rng_{0};
  std::unique_ptr<sim::FrameQueue> frames_;  // exposed, not yet published
  std::unique_ptr<world::GeometricWorld> world_;
  std::unique_ptr<sim::SimulatedVehicle> vehicle_;
  std::optional<TrackingCommand> command_;
  TrackingCommand hold_;
  world::Aabb region_;
  ros_bridge::WorldConvention convention_ = ros_bridge::WorldConvention::kEnu;
  Mat3 C_ = Mat3::Identity();
  std::string frame_id_, encoding_;
  double drop_depth_after_s_ = -1.0;  // a camera failure at this time (< 0: none)
  double sim_rate_hz_ = 200.0, sim_t_ = 0.0, next_frame_s_ = 0.0, next_odom_s_ = 0.0, timeout_s_ = 60.0;
  ros::WallTime t0_;
  long depth_sent_ = 0, odom_sent_ = 0, depth_sent_subscribed_ = 0, odom_sent_subscribed_ = 0;
  bool done_ = false;      // the outcome is known
  bool collided_ = false;  // the vehicle stays where it hit
};

}  // namespace

int main(int argc, char** argv) { return saga::ros_bridge::run_node<SimNode>(argc, argv, "saga_sim_node"); }
