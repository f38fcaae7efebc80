// saga_node: a planner of saga (any name saga eval takes) between a vehicle's depth camera,
// odometry and position controller, over ROS 1.
//
// Subscribes  depth (sensor_msgs/Image: 16UC1 mm or 32FC1 m), odom (nav_msgs/Odometry),
//             goal (geometry_msgs/PoseStamped; RViz's 2D Nav Goal when remapped from
//             /move_base_simple/goal).
// Publishes   position_cmd (quadrotor_msgs/PositionCommand) at the control rate from the current
//             trajectory, path (nav_msgs/Path) of the trajectory flown, candidates
//             (visualization_msgs/MarkerArray: the 15 candidates coloured by score),
//             status (std_msgs/String: the state and failsafes as they change; once a second
//             "figures: ..." with the latency and the messages received).
// The flight is the one saga eval flies: plan::make_flight_planner, plan::Pilot (a plan per depth
// frame, commands at episode.control_rate_hz, the yaw policy of section episode).
// Failsafes: no goal yet -> hover where the first odometry was; depth or odometry older than
// ~stale_timeout (0.2 s), a planner error or a planner that throws -> brake to a stop along the
// current path (the next good plan flies on); NaN in odometry or the goal, wrong encodings and
// sizes -> refused with a throttled error naming them.
// Time: staleness by arrival on the node's own monotonic clock (ROS time jumping back is absorbed
// and said); under /use_sim_time nothing is done before the first /clock.
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <quadrotor_msgs/PositionCommand.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>

#include "saga/core/config.hpp"
#include "saga/core/error.hpp"
#include "saga/plan/flight/flight_config.hpp"
#include "saga/plan/flight/pilot.hpp"
#include "saga/plan/manoeuvres.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "node_common.hpp"
#include "saga_ros/clock.hpp"
#include "saga_ros/fault_injection.hpp"
#include "saga_ros/frames.hpp"
#include "node_figures.hpp"

namespace {

using namespace saga;
using saga::ros_bridge::WorldConvention;

bool finite(const geometry_msgs::Point& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }
bool finite(const geometry_msgs::Vector3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(const geometry_msgs::Quaternion& q) {
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}

class SagaNode {
 public:
  SagaNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    std::string planner_name, models_dir, world_frame, twist_frame, plan_from;
    pnh.param<std::string>("planner", planner_name, "saga");
    pnh.param<std::string>("models_dir", models_dir, SAGA_ROS_DEFAULT_MODELS);
    pnh.param<std::string>("world_frame", world_frame, "enu");
    pnh.param<std::string>("odom_twist_frame", twist_frame, "world");
    pnh.param<std::string>("plan_from", plan_from, "reanchor");
    pnh.param<std::string>("frame_id", frame_id_, "world");
    pnh.param("stale_timeout", stale_s_, 0.2);
    pnh.param("odometry_rate", odometry_rate_hz_, 100.0);
    const Config config = ros_bridge::config_from_parameters(pnh);
    flight_ = plan::read_flight_config(config);
    stack_ = plan::read_flight_stack_config(config, models_dir);
    double speed = flight_.max_speed_mps, pitch = stack_.camera.pitch_deg;
    pnh.param("max_speed", speed, speed);
    pnh.param("camera_pitch_deg", pitch, pitch);
    std::vector<double> offset{stack_.camera.offset_body.x(), stack_.camera.offset_body.y(),
                               stack_.camera.offset_body.z()};
    pnh.param("camera_offset", offset, offset);
    if (offset.size() != 3) throw error("~camera_offset must be [x, y, z] in the body frame (m), got ", offset.size(), " values");
    if (!(stale_s_ > 0.0 && stale_s_ < 10.0)) throw error("~stale_timeout must be in (0, 10) s, got ", stale_s_);
    if (!(odometry_rate_hz_ >= 1.0 && odometry_rate_hz_ <= 10000.0))
      throw error("~odometry_rate must be in [1, 10000] Hz (the rate the vehicle's odometry comes at), got ", odometry_rate_hz_);
    if (!(speed >= plan::kMinFlightSpeedMps && speed <= plan::kMaxFlightSpeedMps))
      throw error("~max_speed must be in [", plan::kMinFlightSpeedMps, ", ", plan::kMaxFlightSpeedMps, "] m/s, got ", speed);
    if (twist_frame != "world" && twist_frame != "body")
      throw error("~odom_twist_frame must be world or body, got '", twist_frame, "'");
    start_ = flight_.start;
    start_.from = plan::parse_plan_from(plan_from, "~plan_from");
    pnh.param("reanchor_position_m", start_.reanchor_position_m, start_.reanchor_position_m);
    pnh.param("reanchor_velocity_mps", start_.reanchor_velocity_mps, start_.reanchor_velocity_mps);
    start_.validate("~");
    stack_.camera.pitch_deg = pitch;
    stack_.camera.offset_body = Vec3(offset[0], offset[1], offset[2]);
    stack_.validate();
    flight_.max_speed_mps = speed;
    twist_in_body_ = twist_frame == "body";
    convention_ = ros_bridge::parse_world_convention(world_frame);
    C_ = ros_bridge::axes_to_saga(convention_);
    const plan::PlannerSpec spec = plan::PlannerSpec::parse(planner_name);
    if (spec.oracle || spec.is_expert())
      throw error("~planner '", planner_name, "' ranks by the true map, which only the simulator has: a node flies from ",
                  "depth and odometry (saga, saga+check, saga+guide, saga-noppe, yopo, ego-planner, fast-planner or a model file)");
    std::string inject;
    pnh.param<std::string>("inject_planner_throw", inject, "");
    planner_ = ros_bridge::inject_planner_throw(plan::make_flight_planner(planner_name, stack_, speed), inject);

    cmd_pub_ = nh.advertise<quadrotor_msgs::PositionCommand>("position_cmd", 10);
    path_pub_ = nh.advertise<nav_msgs::Path>("path", 1, /*latch=*/true);
    candidates_pub_ = nh.advertise<visualization_msgs::MarkerArray>("candidates", 1);
    status_pub_ = nh.advertise<std_msgs::String>("status", 10, /*latch=*/true);
    depth_sub_ = nh.subscribe("depth", 2, &SagaNode::on_depth, this, ros::TransportHints().tcpNoDelay());
    odom_sub_ = nh.subscribe("odom", 10, &SagaNode::on_odom, this, ros::TransportHints().tcpNoDelay());
    goal_sub_ = nh.subscribe("goal", 1, &SagaNode::on_goal, this);
    tick_ = nh.createTimer(ros::Duration(1.0 / flight_.control_rate_hz), &SagaNode::on_tick, this);
    figures_timer_ = nh.createWallTimer(ros::WallDuration(1.0), &SagaNode::on_figures, this);
    say("ready: " + planner_->name() + " at " + std::to_string(speed) + " m/s, world frame " +
        ros_bridge::to_string(convention_) + "; waiting for odometry and a goal");
  }

 private:
  struct Odom {
    Vec3 position, velocity;
    Mat3 R_wb;
    double stamp = 0.0;  // when it arrived (clock_s())
  };

  double now_s() { return clock_s() - t0_; }

  // The node's clock in seconds (saga_ros/clock.hpp): ROS time made monotonic.
  double clock_s() {
    double back = 0.0;
    const double t = clock_.seconds(ros::Time::now().toSec(), &back);
    if (back > 0.0) {
      ROS_WARN_STREAM("saga_node: the clock jumped back by " << back << " s; the node's own time runs on");
      say("clock jumped back by " + std::to_string(back) + " s");
    }
    return t;
  }

  void say(const std::string& text) {
    if (text == last_status_) return;
    last_status_ = text;
    std_msgs::String m;
    m.data = text;
    status_pub_.publish(m);
    ROS_INFO_STREAM("saga_node: " << text);
  }

  // Simulated time (/use_sim_time) before its first /clock message is zero: nothing is stamped,
  // timed or planned until it runs.
  bool waiting_for_clock() {
    if (!ros::Time::now().isZero()) return false;
    say("waiting for /clock (use_sim_time is set)");
    return true;
  }

  void on_odom(const nav_msgs::OdometryConstPtr& msg) {
    if (waiting_for_clock()) return;
    const auto& p = msg->pose.pose;
    const auto& tw = msg->twist.twist.linear;
    if (!finite(p.position) || !finite(p.orientation) || !finite(tw)) {
      ROS_ERROR_THROTTLE(1.0, "saga_node: odometry refused: a position, orientation or velocity is not finite");
      say("odometry refused: a position, orientation or velocity is not finite (NaN or inf)");
      return;
    }
    Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
    if (!(q.norm() > 0.5 && q.norm() < 2.0)) {
      ROS_ERROR_THROTTLE(1.0, "saga_node: odometry refused: orientation quaternion of norm %.3g", q.norm());
      say("odometry refused: its orientation quaternion has norm " + std::to_string(q.norm()) + ", expected 1");
      return;
    }
    Odom o;
    o.R_wb = C_ * q.normalized().toRotationMatrix() * C_;
    o.position = C_ * Vec3(p.position.x, p.position.y, p.position.z);
    const Vec3 v = C_ * Vec3(tw.x, tw.y, tw.z);
    o.velocity = twist_in_body_ ? Vec3(o.R_wb * v) : v;
    o.stamp = clock_s();
    figures_.odometry_arrived(1.0 / odometry_rate_hz_);
    if (!odom_) {
      // The flight starts here: hover at the first odometry, looking where the vehicle looks.
      t0_ = o.stamp;
      const Vec3 fwd = o.R_wb.col(0);
      pilot_.emplace(*planner_, flight_.yaw, o.position, std::atan2(fwd.y(), fwd.x()));
    }
    odom_ = o;
  }

  void on_goal(const geometry_msgs::PoseStampedConstPtr& msg) {
    if (!finite(msg->pose.position)) {
      ROS_ERROR_THROTTLE(1.0, "saga_node: goal refused: its position is not finite");
      say("goal refused: its position is not finite (NaN or inf)");
      return;
    }
    goal_ = C_ * Vec3(msg->pose.position.x, msg->pose.position.y, msg->pose.position.z);
    say("goal set");
  }

  void on_depth(const sensor_msgs::ImageConstPtr& msg) {
    if (waiting_for_clock()) return;
    const ros::WallTime arrived = ros::WallTime::now();
    try {
      const auto d = ros_bridge::depth_from_message(msg->encoding, msg->is_bigendian != 0, msg->width, msg->height,
                                                    msg->step, msg->data.data(), msg->data.size(), stack_.camera.intrinsics.width,
                                                    stack_.camera.intrinsics.height, stack_.camera.max_range_m);
      if (!d.image) {
        ROS_ERROR_STREAM_THROTTLE(1.0, "saga_node: depth refused: " << d.error);
        say("depth refused: " + d.error);
        return;
      }
      last_depth_ = clock_s();
      figures_.depth_arrived(1.0 / flight_.camera_rate_hz);
      if (!pilot_ || !odom_) return say("waiting for odometry");
      if (!goal_) return say("hovering: no goal yet");
      if (stale(odom_->stamp)) return;  // the tick brakes
      const double t = now_s();
      const TrackingCommand ref = reference(t);
      // Odometry has no acceleration: a plan from the measurement keeps the reference's.
      const plan::VehicleState from =
          plan::start_state(start_, ref, plan::VehicleState{odom_->position, odom_->velocity, ref.acceleration}).state;
      const auto r = pilot_->replan(t, *d.image, from, odom_->R_wb, *goal_);
      if (!r) return say("at the goal");
      if (r->status == plan::PlanStatus::kPlannerError) {
        brake(t, "planner error: " + r->error);
        return;
      }
      if (r->status == plan::PlanStatus::kOk) {
        brake_.reset();
        say("flying");
        publish_command(t, /*tick=*/false);  // the new trajectory's first command now, not at the next tick
        figures_.planned((ros::WallTime::now() - arrived).toSec(), (ros::Time::now() - msg->header.stamp).toSec());
        publish_plan(*r, from.position, odom_->R_wb);
      }
    } catch (const std::exception& e) {
      // The planner (or the frame's way to it) failed: no new plan, so the stop along the path.
      ROS_ERROR_STREAM_THROTTLE(1.0, "saga_node: depth frame not planned: " << e.what());
      if (pilot_ && odom_ && goal_) brake(now_s(), std::string("planner failed: ") + e.what());
    }
  }

  bool stale(double stamp_s) { return clock_s() - stamp_s > stale_s_; }

  TrackingCommand reference(double t) const { return brake_ ? brake_->sample(t) : pilot_->reference(t); }

  // A stop along the current path: the reference's velocity brought to rest straight ahead.
  void brake(double t, const std::string& why) {
    if (!brake_) {
      const TrackingCommand ref = pilot_->reference(t);
      const Mat3& R = odom_->R_wb;  // brake() is called only once odometry came
      State s;
      s.velocity = R.transpose() * ref.velocity;
      s.acceleration = R.transpose() * ref.acceleration;
      brake_ = plan::FlownTrajectory{plan::brake_trajectory(s, stack_.limits.max_accel_mps2), R, ref.position, t};
    }
    ROS_WARN_STREAM_THROTTLE(1.0, "saga_node: braking: " << why);
    say("braking: " + why);
  }

  void on_tick(const ros::TimerEvent&) {
    if (waiting_for_clock()) return;
    if (!pilot_ || !odom_) return;
    const double t = now_s();
    if (goal_ && pilot_->flying()) {
      if (stale(odom_->stamp)) brake(t, "odometry older than " + std::to_string(stale_s_) + " s");
      else if (last_depth_ < 0.0 || stale(last_depth_)) brake(t, "depth older than " + std::to_string(stale_s_) + " s");
    }
    publish_command(t, /*tick=*/true);
  }

  // The command at t. Only a control tick steps the yaw (by one control period, as saga eval
  // does); the extra command after a plan keeps it, or the yaw would turn faster than its limit.
  void publish_command(double t, bool tick) {
    const double dt = 1.0 / flight_.control_rate_hz;
    TrackingCommand c = pilot_->command(t, odom_->position, goal_ ? *goal_ : odom_->position, tick ? dt : 0.0);
    if (brake_) {
      const TrackingCommand b = brake_->sample(t);
      c.position = b.position;
      c.velocity = b.velocity;
      c.acceleration = b.acceleration;
    }
    quadrotor_msgs::PositionCommand m;
    m.header.stamp = ros::Time::now();
    m.header.frame_id = frame_id_;
    ros_bridge::set_xyz(m.position, C_ * c.position);
    ros_bridge::set_xyz(m.velocity, C_ * c.velocity);
    ros_bridge::set_xyz(m.acceleration, C_ * c.acceleration);
    const double sign = convention_ == WorldConvention::kNed ? -1.0 : 1.0;  // heading about z down
    m.yaw = sign * c.yaw_rad;
    if (tick) {
      yaw_dot_ = last_yaw_ ? std::remainder(c.yaw_rad - *last_yaw_, 2 * kPi) / dt : 0.0;
      last_yaw_ = c.yaw_rad;
    }
    m.yaw_dot = sign * yaw_dot_;
    m.trajectory_id = trajectory_id_;
    m.trajectory_flag = pilot_->flying() ? quadrotor_msgs::PositionCommand::TRAJECTORY_STATUS_READY
                                         : quadrotor_msgs::PositionCommand::TRAJECTORY_STATUS_EMPTY;
    cmd_pub_.publish(m);
  }

  void publish_plan(const plan::PlanResult& r, const Vec3& origin, const Mat3& R_wb) {
    ++trajectory_id_;
    const auto stamp = ros::Time::now();
    nav_msgs::Path path;
    path.header.stamp = stamp;
    path.header.frame_id = frame_id_;
    const Trajectory& q = r.best().trajectory;
    for (int k = 0; k <= 30; ++k) {
      const double tau = q.duration() * k / 30.0;
      geometry_msgs::PoseStamped ps;
      ps.header = path.header;
      ps.header.stamp = stamp + ros::Duration(tau);
      ros_bridge::set_xyz(ps.pose.position, C_ * (origin + R_wb * q.position(tau)));
      ps.pose.orientation.w = 1.0;
      path.poses.push_back(ps);
    }
    path_pub_.publish(path);
    visualization_msgs::MarkerArray markers;
    double lo = 1e300, hi = -1e300;
    for (const auto& c : r.candidates)
      if (std::isfinite(c.score)) lo = std::min(lo, c.score), hi = std::max(hi, c.score);
    for (size_t i = 0; i < r.candidates.size(); ++i) {
      const auto& c = r.candidates[i];
      visualization_msgs::Marker mk;
      mk.header = path.header;
      mk.ns = "candidates";
      mk.id = static_cast<int>(i);
      mk.type = visualization_msgs::Marker::LINE_STRIP;
      mk.action = visualization_msgs::Marker::ADD;
      mk.pose.orientation.w = 1.0;
      mk.scale.x = static_cast<int>(i) == r.chosen ? 0.08 : 0.03;
      // Low score (better) green, high red; the chosen one opaque.
      const double s = std::isfinite(c.score) && hi > lo ? (c.score - lo) / (hi - lo) : 0.5;
      mk.color.r = static_cast<float>(s), mk.color.g = static_cast<float>(1 - s), mk.color.b = 0.1f;
      mk.color.a = static_cast<int>(i) == r.chosen ? 1.0f : 0.5f;
      const Trajectory& tr = c.trajectory;
      if (tr.duration() > 0)
        for (int k = 0; k <= 15; ++k) {
          geometry_msgs::Point pt;
          ros_bridge::set_xyz(pt, C_ * (origin + R_wb * tr.position(tr.duration() * k / 15.0)));
          mk.points.push_back(pt);
        }
      markers.markers.push_back(mk);
    }
    candidates_pub_.publish(markers);
  }

  // Once a second on status: the latency over every planned frame so far and the messages received.
  void on_figures(const ros::WallTimerEvent&) {
    if (!figures_.any()) return;
    std_msgs::String m;
    m.data = figures_.text();
    status_pub_.publish(m);
  }

 public:
  ~SagaNode() {
    if (figures_.any()) std::printf("saga_node: %s\n", figures_.text().c_str());
  }

 private:
  ros::Publisher cmd_pub_, path_pub_, candidates_pub_, status_pub_;
  ros::Subscriber depth_sub_, odom_sub_, goal_sub_;
  ros::Timer tick_;
  ros::WallTimer figures_timer_;
  plan::FlightConfig flight_;       // section episode's flight keys, ~max_speed over them
  double odometry_rate_hz_ = 100.0;  // ~odometry_rate: what the figures count a late odometry message by
  plan::FlightStackConfig stack_;
  std::unique_ptr<plan::Planner> planner_;
  std::optional<plan::Pilot> pilot_;
  std::optional<plan::FlownTrajectory> brake_;
  std::optional<Odom> odom_;
  std::optional<Vec3> goal_;
  std::optional<double> last_yaw_;  // at the last control tick
  double yaw_dot_ = 0.0;
  double t0_ = 0.0, last_depth_ = -1.0;  // clock_s() of the first odometry and the last depth (-1: none)
  ros_bridge::MonotonicClock clock_;
  WorldConvention convention_ = WorldConvention::kEnu;
  Mat3 C_ = Mat3::Identity();
  double stale_s_ = 0.2;
  bool twist_in_body_ = false;
  plan::StartPolicy start_;  // where each plan starts (~plan_from)
  std::string frame_id_, last_status_;
  std::uint32_t trajectory_id_ = 0;
  ros_bridge::NodeFigures figures_;
};

}  // namespace

int main(int argc, char** argv) { return saga::ros_bridge::run_node<SagaNode>(argc, argv, "saga_node"); }
