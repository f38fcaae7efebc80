#pragma once
// saga_node's figures (docs/ros.md): how many depth and odometry messages came and how many late,
// and the latency of every planned frame from its arrival and from its stamp to the command.
#include <ros/ros.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

namespace saga::ros_bridge {

class NodeFigures {
 public:
  // A message of a topic arrived now; late when more than 1.5 periods after the one before.
  void depth_arrived(double period_s) { count(depth_, period_s); }
  void odometry_arrived(double period_s) { count(odom_, period_s); }
  // A planned frame: depth arrival (and the message's stamp) to the command's publication.
  void planned(double from_arrival_s, double from_stamp_s) {
    latencies_.push_back(from_arrival_s);
    stamp_latencies_.push_back(from_stamp_s);
  }
  bool any() const { return depth_.count > 0 || odom_.count > 0; }

  std::string text() const {
    std::ostringstream os;
    os << "figures: " << latencies_.size() << " frames planned; depth arrival -> command " << median_p95(latencies_)
       << "; depth stamp -> command " << median_p95(stamp_latencies_) << "; received " << depth_.count << " depth ("
       << depth_.late << " late), " << odom_.count << " odometry (" << odom_.late << " late)";
    return os.str();
  }

 private:
  struct Arrivals {
    long count = 0, late = 0;
    ros::WallTime last;
  };
  static void count(Arrivals& a, double period_s) {
    const ros::WallTime now = ros::WallTime::now();
    if (a.count > 0 && (now - a.last).toSec() > 1.5 * period_s) ++a.late;
    a.last = now;
    ++a.count;
  }
  static std::string median_p95(std::vector<double> v) {
    if (v.empty()) return "-";
    std::sort(v.begin(), v.end());
    std::ostringstream os;
    os.precision(3);
    os << "median " << 1e3 * v[v.size() / 2] << " ms, p95 "
       << 1e3 * v[std::min(v.size() - 1, static_cast<size_t>(0.95 * static_cast<double>(v.size())))] << " ms";
    return os.str();
  }

  Arrivals depth_, odom_;
  std::vector<double> latencies_, stamp_latencies_;
};

}  // namespace saga::ros_bridge
