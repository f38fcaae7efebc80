#pragma once
// Pictures: 16-bit depth PNGs in millimetres (ROS 16UC1: 0 = no measurement), colour previews,
// and the top view of a map.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "saga/world/camera.hpp"
#include "saga/world/map.hpp"

namespace saga::world {

// One depth pixel as a 16UC1 image stores it: millimetres in 1..65535, 0 for no return; and back.
inline std::uint16_t depth_to_millimetres(float d) {
  return DepthImage::is_hit(d) ? static_cast<std::uint16_t>(std::clamp(std::lround(d * 1000.0), 1L, 65535L)) : 0;
}
inline float depth_from_millimetres(std::uint16_t mm) { return mm == 0 ? DepthImage::kNoHit : mm * 1e-3f; }

void write_depth_png_mm(const DepthImage& image, const std::string& path);
// The same PNG in memory (datasets store many of them); compression 0-9.
std::string encode_depth_png_mm(const DepthImage& image, int compression = 3);
// Images larger than this a side are refused from the PNG header, before decoding.
constexpr std::uint32_t kMaxDepthImageSide = 8192;
DepthImage decode_depth_png_mm(const char* png, std::size_t size, const std::string& what);
// Reads a 16UC1 PNG (millimetres) back; 0 becomes kNoHit. Throws on a missing or 8-bit file.
DepthImage read_depth_png_mm(const std::string& path);
// Turbo colour map from near (red) to far (blue), no-hit pixels black.
void write_depth_preview(const DepthImage& image, double max_range_m, const std::string& path);

struct TopViewOptions {
  double pixels_per_m = 10.0;
  std::vector<std::vector<Vec3>> paths;  // optional polylines to draw (world, m)
  std::vector<Eigen::Vector3i> path_colours;  // BGR 0-255 per path (default blue)
  std::vector<std::string> path_labels;       // legend entries per path
  std::vector<std::vector<Vec3>> fans;   // thin grey polylines under the paths (candidate fans)
  std::vector<Vec3> speed_path;          // a path coloured by speed (with a colour bar)
  std::vector<double> speeds;            // m/s, one per speed_path point
  double max_speed = 0.0;                // colour bar range; 0 = the largest speed
};
void write_top_view(const MapSpec& spec, const std::string& path, const TopViewOptions& options = {});

}  // namespace saga::world
