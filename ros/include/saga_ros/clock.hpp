#pragma once
// saga_node's own clock: ROS time (simulated time where /use_sim_time is set) made monotonic. A
// jump back (a simulator reset, a system clock stepped back) is added to an offset, so that the
// node's time runs on without a gap and the stale-data failsafes keep their meaning. No ROS types
// (tested without a master).
namespace saga::ros_bridge {

class MonotonicClock {
 public:
  // The node's time for ROS time `ros_s`; `jumped_back_s` (when given) gets the size of a jump
  // back found at this reading, 0 otherwise. A step back of up to 1 ms is not a jump.
  double seconds(double ros_s, double* jumped_back_s = nullptr);

 private:
  double last_ros_s_ = 0.0, shift_s_ = 0.0;
};

}  // namespace saga::ros_bridge
