#pragma once
// A map as Python holds it: its spec (start, goal, obstacles) and the world that answers
// distances and rays, shared by the cameras, planners and environments that use it.
#include <cstdint>
#include <memory>

#include "saga/world/geometric_world.hpp"
#include "saga/world/map.hpp"
#include "saga/world/world.hpp"

namespace saga::python {

struct MapHandle {
  world::MapSpec spec;
  std::shared_ptr<const world::World> world;
  bool exact = true;

  static std::shared_ptr<MapHandle> exact_map(world::MapSpec s) {
    auto h = std::make_shared<MapHandle>();
    h->world = std::make_shared<world::GeometricWorld>(s);
    h->spec = std::move(s);
    return h;
  }
};

}  // namespace saga::python
