#pragma once
// Hand-built scenes on the classical planners' occupancy grid.
#include "saga/core/types.hpp"
#include "saga/mapping/occupancy_map.hpp"

namespace saga::mapping::testing {

// An empty map whose box of `size` is centred on (0, 0, centre_z), occupied cells inflated by
// `inflation`.
inline OccupancyMap centred_map(const Vec3& size, double inflation, double centre_z = 1.5) {
  OccupancyConfig c;
  c.size_m = size;
  c.inflation_m = inflation;
  OccupancyMap m(c);
  m.move_to(Vec3(0, 0, centre_z));
  return m;
}

// A pillar of `radius` around the vertical line through (x, y): the cells of the points 5 cm
// apart across it, from z_from up to z_to in 0.1 m steps, marked occupied.
inline void mark_pillar(OccupancyMap& m, double x, double y, double radius, double z_from = 0.0, double z_to = 3.0) {
  for (double dx = -radius; dx <= radius; dx += 0.05)
    for (double dy = -radius; dy <= radius; dy += 0.05)
      for (double z = z_from; z < z_to; z += 0.1)
        if (dx * dx + dy * dy <= radius * radius) m.set(m.cell_of(Vec3(x + dx, y + dy, z)), Occupancy::kOccupied);
}

}  // namespace saga::mapping::testing
