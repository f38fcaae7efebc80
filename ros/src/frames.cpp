#include "saga_ros/frames.hpp"

#include <cmath>
#include <cstring>

#include "saga/core/error.hpp"

namespace saga::ros_bridge {

WorldConvention parse_world_convention(const std::string& name) {
  if (name == "enu") return WorldConvention::kEnu;
  if (name == "nwu") return WorldConvention::kNwu;
  if (name == "ned") return WorldConvention::kNed;
  throw error("world frame convention '", name, "' is not one of enu, nwu, ned");
}

std::string to_string(WorldConvention c) {
  switch (c) {
    case WorldConvention::kEnu: return "enu";
    case WorldConvention::kNwu: return "nwu";
    case WorldConvention::kNed: return "ned";
  }
  return "?";
}

Mat3 axes_to_saga(WorldConvention c) {
  if (c == WorldConvention::kNed) return Vec3(1.0, -1.0, -1.0).asDiagonal();
  return Mat3::Identity();
}

DepthResult depth_from_message(const std::string& encoding, bool big_endian, std::uint32_t width,
                               std::uint32_t height, std::uint32_t step, const std::uint8_t* data, std::size_t size,
                               int expected_width, int expected_height, double max_range_m) {
  DepthResult r;
  const auto fail = [&r](auto&&... parts) {
    r.error = error(parts...).what();
    return r;
  };
  const bool mm = encoding == "16UC1";
  const bool metres = encoding == "32FC1";
  if (!mm && !metres)
    return fail("depth image encoding '", encoding, "' is not supported: expected 16UC1 (mm) or 32FC1 (m)");
  if (static_cast<int>(width) != expected_width || static_cast<int>(height) != expected_height)
    return fail("depth image is ", width, "x", height, ", the camera (section camera) is ", expected_width, "x",
                expected_height);
  const std::size_t bytes = mm ? 2 : 4;
  if (step < width * bytes) return fail("depth image row step ", step, " is shorter than ", width, " x ", bytes, " bytes");
  if (size < static_cast<std::size_t>(step) * height)
    return fail("depth image holds ", size, " bytes, ", height, " rows of ", step, " need ", std::size_t{step} * height);
  const bool swap = big_endian;  // this machine is little-endian (x86-64, arm64)
  world::DepthImage img;
  img.width = expected_width;
  img.height = expected_height;
  img.depth.resize(static_cast<std::size_t>(width) * height);
  for (std::uint32_t v = 0; v < height; ++v) {
    const std::uint8_t* row = data + static_cast<std::size_t>(v) * step;
    for (std::uint32_t u = 0; u < width; ++u) {
      double d;
      if (mm) {
        std::uint8_t b[2] = {row[2 * u], row[2 * u + 1]};
        if (swap) std::swap(b[0], b[1]);
        std::uint16_t raw;
        std::memcpy(&raw, b, 2);
        d = raw * 1e-3;
      } else {
        std::uint8_t b[4] = {row[4 * u], row[4 * u + 1], row[4 * u + 2], row[4 * u + 3]};
        if (swap) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
        float f;
        std::memcpy(&f, b, 4);
        d = f;
      }
      const bool hit = std::isfinite(d) && d > 0.0 && d <= max_range_m;
      img.depth[static_cast<std::size_t>(v) * width + u] = hit ? static_cast<float>(d) : world::DepthImage::kNoHit;
    }
  }
  r.image = std::move(img);
  return r;
}

}  // namespace saga::ros_bridge
