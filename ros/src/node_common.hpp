#pragma once
// What saga_node and saga_sim_node share: the configuration from private parameters, and main.
#include <ros/ros.h>

#include <exception>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/error.hpp"
#include "saga/core/types.hpp"

namespace saga::ros_bridge {

// As saga's --config and --set: the built-in defaults (configs/default.yaml), then the YAML file
// ~config, then each "section.key=value" of ~set (a list of them, or one). Anything else under
// ~set is an error, not a silently ignored override.
inline Config config_from_parameters(ros::NodeHandle& pnh) {
  std::string path;
  pnh.param<std::string>("config", path, "");
  Config config;
  if (!path.empty()) config.merge(Config::load(path));
  XmlRpc::XmlRpcValue set;
  if (!pnh.getParam("set", set)) return config;
  const auto bad = [] { return error("~set must be a list of \"section.key=value\" strings"); };
  if (set.getType() == XmlRpc::XmlRpcValue::TypeString) {
    config.set(static_cast<std::string>(set));
  } else if (set.getType() == XmlRpc::XmlRpcValue::TypeArray) {
    for (int i = 0; i < set.size(); ++i) {
      if (set[i].getType() != XmlRpc::XmlRpcValue::TypeString) throw bad();
      config.set(static_cast<std::string>(set[i]));
    }
  } else {
    throw bad();
  }
  return config;
}

// Writes v into a message's x, y, z (geometry_msgs Point, Vector3, ...).
template <class Xyz>
void set_xyz(Xyz& m, const Vec3& v) {
  m.x = v.x();
  m.y = v.y();
  m.z = v.z();
}

// Writes q into a geometry_msgs/Quaternion.
template <class Q>
void set_quaternion(Q& m, const Eigen::Quaterniond& q) {
  m.w = q.w();
  m.x = q.x();
  m.y = q.y();
  m.z = q.z();
}

// ros::init, the node, ros::spin; a node that cannot start says why and exits 2.
template <class Node>
int run_node(int argc, char** argv, const char* name) {
  ros::init(argc, argv, name);
  ros::NodeHandle nh, pnh("~");
  try {
    Node node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM(name << ": " << e.what());
    return 2;
  }
  return 0;
}

}  // namespace saga::ros_bridge
