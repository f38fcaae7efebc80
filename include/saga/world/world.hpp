#pragma once
// The world the planner flies in: anything that answers distance and ray queries.
// GeometricWorld (exact primitives) and PointCloudWorld (imported clouds) implement it.
#include <optional>
#include <vector>

#include "saga/core/types.hpp"
#include "saga/world/obstacles.hpp"

namespace saga::world {

// One camera frame's rays in the world frame: pixel (u, v) has direction
// R_wo * [(u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1], so a hit's ray parameter is its z-depth.
struct PinholeView {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Vec3 origin = Vec3::Zero();          // camera centre, world
  Mat3 R_wo = Mat3::Identity();        // world-from-optical rotation
  double max_depth_m = 20.0;

  Vec3 direction(int u, int v) const {
    return R_wo * Vec3((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1.0);
  }
};

class World {
 public:
  virtual ~World() = default;
  // Distance from p to the nearest obstacle surface (m); negative inside a solid obstacle where
  // the representation knows inside from outside. Includes the ground when the world has one.
  virtual double distance(const Vec3& p) const = 0;
  // The same without the ground: the distance to the nearest obstacle proper (the benchmark's
  // Avg./Min. Safety; +inf when there is none). Worlds without a separate ground answer distance.
  virtual double obstacle_distance(const Vec3& p) const { return distance(p); }
  // Ray parameter of the first hit with t in (0, t_max), nullopt if none.
  virtual std::optional<double> raycast(const Vec3& origin, const Vec3& dir, double t_max) const = 0;
  // Region the world describes (the map's extent).
  virtual Aabb bounds() const = 0;
  // Z-depth of every pixel, row-major, +inf where nothing is hit within max_depth_m.
  // The default casts one ray per pixel; implementations may do better.
  virtual void render_depth(const PinholeView& view, std::vector<float>& depth) const;
};

}  // namespace saga::world
