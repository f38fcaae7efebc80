#pragma once
// The configuration sections the world owns, each read by its reader so that a bad key or value
// is refused when a configuration loads (a program checks the sections of every layer it links:
// saga's check_every_section, Python's Config).
#include "saga/core/config.hpp"

namespace saga::world {

// camera, esdf and the generators' pillars, forest, rings and walls.
void check_world_sections(const Config& config);

}  // namespace saga::world
