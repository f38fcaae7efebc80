#pragma once
// A world given as points: exact nearest-point distance through a k-d tree (nanoflann) and rays
// through a voxel occupancy map (3-D DDA). Distances are unsigned (a cloud has no inside).
#include <cstdint>
#include <memory>
#include <vector>

#include "saga/world/point_cloud_io.hpp"
#include "saga/world/world.hpp"

namespace saga::world {

class PointCloudWorld final : public World {
 public:
  PointCloudWorld(PointCloud points, double voxel_m = 0.1, bool ground = true);
  ~PointCloudWorld() override;

  double distance(const Vec3& p) const override;
  std::optional<double> raycast(const Vec3& origin, const Vec3& dir, double t_max) const override;
  Aabb bounds() const override { return bounds_; }

  // Nearest-point distance by brute force (tests).
  double distance_brute_force(const Vec3& p) const;
  size_t size() const { return points_.size(); }
  bool occupied(const Vec3& p) const;

 private:
  struct Tree;
  PointCloud points_;
  std::unique_ptr<Tree> tree_;
  bool ground_;
  Aabb bounds_;
  double voxel_;
  Eigen::Vector3i dims_;
  std::vector<std::uint8_t> voxels_;
  Vec3 voxel_origin_ = Vec3::Zero();
};

// Samples the surfaces of a map's obstacles as points `spacing_m` apart (the 0.1 m clouds of the
// Ego/Fast-planner generators), for exporting maps and for tests.
PointCloud sample_surface_points(const class GeometricWorld& world, double spacing_m);

}  // namespace saga::world
