#pragma once
// The exact description of a map: obstacles, ground, flight region, start and goal.
#include <cstdint>
#include <string>
#include <vector>

#include "saga/world/obstacles.hpp"

namespace saga::world {

struct MapSpec {
  std::string generator = "custom";
  std::uint64_t seed = 0;
  Aabb bounds;                 // flight region, world frame (m)
  Vec3 start = Vec3::Zero();   // m, world
  Vec3 goal = Vec3::Zero();    // m, world
  bool ground = true;          // the plane z = 0 is an obstacle
  std::vector<Obstacle> obstacles;

  void validate() const;  // throws saga::Error naming the first bad obstacle or bound
};

}  // namespace saga::world
