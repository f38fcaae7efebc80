#include "saga/world/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::world {

ClearanceStats clearance_at_height(const MapSpec& map, double z, int samples, std::uint64_t seed,
                                   double free_distance_m) {
  if (samples < 1) throw error("clearance: samples must be >= 1, got ", samples);
  if (!std::isfinite(z)) throw error("clearance: the height must be finite, got ", z);
  if (!(free_distance_m >= 0.0)) throw error("clearance: free distance must be >= 0 m, got ", free_distance_m);
  MapSpec obstacles_only = map;
  obstacles_only.ground = false;
  const GeometricWorld world(std::move(obstacles_only));
  Rng rng(seed);
  std::vector<double> d;
  d.reserve(static_cast<size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    // One draw a statement, y before x (the order GCC gave the unsequenced arguments this was
    // first written with, so that every figure made since is made again; clang's was the other).
    const double y = rng.uniform(map.bounds.min.y(), map.bounds.max.y());
    const double x = rng.uniform(map.bounds.min.x(), map.bounds.max.x());
    const Vec3 p(x, y, z);
    const double dist = world.distance(p);
    if (dist > free_distance_m) d.push_back(dist);
  }
  ClearanceStats s;
  s.samples = samples;
  s.free = static_cast<int>(d.size());
  if (d.empty()) return s;
  double sum = 0.0;
  for (double x : d) sum += x;
  s.mean_m = sum / static_cast<double>(d.size());
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  s.median_m = d[d.size() / 2];
  return s;
}

}  // namespace saga::world
