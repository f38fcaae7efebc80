#include "saga/world/sections.hpp"

#include "saga/world/camera.hpp"
#include "saga/world/esdf.hpp"
#include "saga/world/generators.hpp"

namespace saga::world {

void check_world_sections(const Config& c) {
  read_camera(c);
  read_esdf(c);
  read_pillars(c.section("pillars"), c.source() + ": pillars");
  read_forest(c.section("forest"), c.source() + ": forest");
  read_rings(c.section("rings"), c.source() + ": rings");
  read_walls(c.section("walls"), c.source() + ": walls");
}

}  // namespace saga::world
