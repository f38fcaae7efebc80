#include "saga_ros/clock.hpp"

namespace saga::ros_bridge {

double MonotonicClock::seconds(double ros_s, double* jumped_back_s) {
  double back = 0.0;
  if (last_ros_s_ > 0.0 && ros_s + 0.001 < last_ros_s_) {
    back = last_ros_s_ - ros_s;
    shift_s_ += back;
  }
  if (jumped_back_s) *jumped_back_s = back;
  last_ros_s_ = ros_s;
  return ros_s + shift_s_;
}

}  // namespace saga::ros_bridge
