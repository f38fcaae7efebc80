#pragma once
// Pictures: 16-bit depth PNGs in millimetres (ROS 16UC1: 0 = no measurement), colour previews,
// and the top view of a map.
#include <string>
#include <vector>

#include "saga/world/camera.hpp"
#include "saga/world/map.hpp"

namespace saga::world {

void write_depth_png_mm(const DepthImage& image, const std::string& path);
// Reads a 16UC1 PNG (millimetres) back; 0 becomes kNoHit. Throws on a missing or 8-bit file.
DepthImage read_depth_png_mm(const std::string& path);
// Turbo colour map from near (red) to far (blue), no-hit pixels black.
void write_depth_preview(const DepthImage& image, double max_range_m, const std::string& path);

struct TopViewOptions {
  double pixels_per_m = 10.0;
  std::vector<std::vector<Vec3>> paths;  // optional polylines to draw (world, m)
};
void write_top_view(const MapSpec& spec, const std::string& path, const TopViewOptions& options = {});

}  // namespace saga::world
