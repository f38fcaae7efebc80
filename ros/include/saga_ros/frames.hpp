#pragma once
// What saga_node reads from and writes to ROS topics, in saga's own terms, without ROS types:
// world-frame conventions and depth images (tested without a ROS master, tests/ros/).
//
// saga's world frame has z up; its body frame is x forward, y left, z up (FLU). A vehicle's
// odometry may be ENU or NWU (z up, FLU body: the same axes as saga's up to a rotation about z,
// which the planner does not care about) or NED (z down, FRD body). NED maps to saga by
// C = diag(1, -1, -1) on both sides: p_saga = C p_ned, R_saga = C R_ned C.
#include <cstdint>
#include <optional>
#include <string>

#include "saga/core/types.hpp"
#include "saga/world/camera.hpp"

namespace saga::ros_bridge {

enum class WorldConvention { kEnu, kNwu, kNed };
WorldConvention parse_world_convention(const std::string& name);  // "enu", "nwu", "ned"; throws naming the choices
std::string to_string(WorldConvention c);

// The change of axes from the convention's frame to saga's (its own inverse).
Mat3 axes_to_saga(WorldConvention c);

// A depth image from a sensor_msgs/Image's fields: "16UC1" in millimetres or "32FC1" in metres
// (0, NaN, inf and values past max_range_m are no return). Any other encoding, a size other
// than width x height, a row step too short for the width or data too short for the rows are
// refused: the error says what was received and what is expected.
struct DepthResult {
  std::optional<world::DepthImage> image;
  std::string error;  // when !image
};
DepthResult depth_from_message(const std::string& encoding, bool big_endian, std::uint32_t width,
                               std::uint32_t height, std::uint32_t step, const std::uint8_t* data, std::size_t size,
                               int expected_width, int expected_height, double max_range_m);

}  // namespace saga::ros_bridge
