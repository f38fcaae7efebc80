#pragma once
// A world of exact primitives with a uniform 2-D grid over x-y as spatial index: obstacles are
// mostly tall and the maps wide, so a column index prunes as well as an octree at a fraction of
// the cost. Distance queries search rings of cells outwards; rays walk the cells (2-D DDA);
// depth images are rendered object by object over each obstacle's projected bounding box.
#include <vector>

#include "saga/world/map.hpp"
#include "saga/world/world.hpp"

namespace saga::world {

struct GridIndexConfig {
  double cell_size_m = 2.0;
};

class GeometricWorld final : public World {
 public:
  explicit GeometricWorld(MapSpec spec, const GridIndexConfig& index = {});

  double distance(const Vec3& p) const override;
  double obstacle_distance(const Vec3& p) const override;
  std::optional<double> raycast(const Vec3& origin, const Vec3& dir, double t_max) const override;
  Aabb bounds() const override { return spec_.bounds; }
  void render_depth(const PinholeView& view, std::vector<float>& depth) const override;

  // Brute force over every obstacle, for tests and as the reference.
  double distance_brute_force(const Vec3& p) const;
  double obstacle_distance_brute_force(const Vec3& p) const;
  std::optional<double> raycast_brute_force(const Vec3& origin, const Vec3& dir, double t_max) const;
  // The same image as render_depth by one ray per pixel (World's default path).
  void render_depth_per_ray(const PinholeView& view, std::vector<float>& depth) const;

  const MapSpec& spec() const { return spec_; }

 private:
  struct CellRange {
    int i0, i1, j0, j1;
  };
  CellRange cells_of(const Aabb& box) const;
  // min(best, the nearest obstacle's signed distance).
  double nearest_obstacle(const Vec3& p, double best) const;
  // Obstacles whose x-y bounds overlap the disc of `radius` around (x, y), each listed once.
  void gather(double x, double y, double radius, std::vector<int>& out) const;

  MapSpec spec_;
  std::vector<Aabb> obstacle_bounds_;
  double cell_ = 2.0;
  double x0_ = 0, y0_ = 0;  // grid origin
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_start_;  // CSR: obstacles of cell c are items_[cell_start_[c] .. cell_start_[c+1])
  std::vector<int> items_;
};

}  // namespace saga::world
