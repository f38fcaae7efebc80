#pragma once
// How cluttered a map is where the vehicle flies: the distance from random free points of a
// horizontal slice to the nearest obstacle. Its mean is what a planner's Avg. Safety is up against
// (a planner that keeps its distance does better than random points, but not by metres), so it
// tells two benchmarks' clutter apart where only their safety figures are published.
#include <cstdint>

#include "saga/world/map.hpp"

namespace saga::world {

struct ClearanceStats {
  int samples = 0;            // points drawn
  int free = 0;               // of them farther than free_distance_m from every obstacle
  double mean_m = 0.0;        // over the free points
  double median_m = 0.0;
};

// Uniform points over the map's x-y bounds at height z; obstacles only (the ground is left out:
// at the flight height it would cap every distance at z). Seeded, so the same map gives the same
// figures. Throws saga::Error for samples < 1, a non-finite z or free_distance_m < 0.
ClearanceStats clearance_at_height(const MapSpec& map, double z, int samples, std::uint64_t seed,
                                   double free_distance_m);

}  // namespace saga::world
