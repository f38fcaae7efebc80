#pragma once
// The Euclidean signed distance field of a region of the occupancy map (Fast-planner's ESDF,
// Zhou et al. 2019): the exact distance transform of Felzenszwalb and Huttenlocher, one pass per
// axis, between cell centres; positive in free (and unknown) space, the distance to the nearest
// occupied cell; negative in occupied space, minus the distance to the nearest free cell.
// Trilinear value and gradient between the centres.
#include <vector>

#include "saga/mapping/occupancy_map.hpp"

namespace saga::mapping {

class LocalEsdf {
 public:
  // Over the cells of `map` whose centres lie in `region` (clipped to the map's box; the whole
  // box by default). Occupied is the map's occupancy before inflation. Distances are capped at
  // `cap_m` (beyond: cap_m), and the field is +cap_m everywhere when nothing is occupied.
  void compute(const OccupancyMap& map, const world::Aabb* region = nullptr, double cap_m = 10.0);

  // Trilinear in the centres, clamped to the region; `gradient` (optional) is its gradient
  // (zero across the region's faces, where it is clamped).
  double distance(const Vec3& p, Vec3* gradient = nullptr) const;
  double at(const Cell& c) const;  // the value at a cell of the region (cap_m outside)

  Cell region_min() const { return lo_; }
  Eigen::Vector3i dims() const { return n_; }

 private:
  double resolution_ = 0.1;
  double cap_ = 10.0;
  Cell lo_ = Cell::Zero();
  Eigen::Vector3i n_ = Eigen::Vector3i::Zero();
  std::vector<float> values_;  // x-major, z innermost
};

// The exact 1-D squared distance transform: d[q] = min_p (q - p)^2 + f[p] over a sampled
// function f (Felzenszwalb and Huttenlocher 2012), `f` of `n` values with stride `stride`;
// written into `out` with the same layout. `v`, `z` are scratch of n and n + 1 entries.
void distance_transform_1d(const float* f, float* out, int n, int stride, std::vector<int>& v, std::vector<float>& z);

}  // namespace saga::mapping
