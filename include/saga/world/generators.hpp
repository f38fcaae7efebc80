#pragma once
// Seeded map generators. Every number lives in a config struct (and section pillars, forest, rings or walls of configs/default.yaml); the same
// config and seed give the same map, bit for bit. A request that cannot be met throws saga::Error.
#include <cstdint>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/world/map.hpp"

namespace saga::world {

// The benchmark protocol of docs/benchmark.md.
struct PillarsConfig {
  double x_min = -40, x_max = 40, y_min = -20, y_max = 20;  // m
  double z_max = 6.0;                   // top of the flight region (m)
  double density_per_m2 = 0.0625;       // pillars per square metre of the map (YOPO's world: one per 4 x 4 m; dense: 0.125)
  double diameter_min = 0.25, diameter_max = 1.05;  // m
  double height_min = 7.0, height_max = 9.0;        // m, from the ground
  double min_center_spacing = 1.2;      // m between pillar centres
  double keep_out = 2.0;                // m of free space around start and goal (to the surface)
  double start_x = -35, goal_x = 35;    // m
  double start_goal_y_range = 15.0;     // start/goal y uniform in [-range, range]
  double flight_z = 1.5;                // m, start and goal height
  int max_attempts_per_pillar = 200;
  // Pillars also fill a band this wide around the region, at the same density, drawn after the
  // region's own (which stay the same for a seed whatever the band): a flight that strays from
  // the region still meets clutter, instead of open space that draws it round the field.
  double surround_m = 10.0;
};

// Tilted tree trunks of varied radius.
struct ForestConfig {
  double x_min = -40, x_max = 40, y_min = -20, y_max = 20;
  double z_max = 6.0;
  double density_per_m2 = 0.08;
  double radius_min = 0.1, radius_max = 0.45;
  double height_min = 7.0, height_max = 12.0;
  double max_tilt_deg = 15.0;
  double min_center_spacing = 1.5;
  double keep_out = 2.0;
  double start_x = -35, goal_x = 35, start_goal_y_range = 15.0, flight_z = 1.5;
  int max_attempts_per_tree = 200;
};

// Pillars plus vertical elliptical rings (the Ego/Fast-planner random map).
struct RingsConfig {
  PillarsConfig pillars;     // density etc. of the pillar part
  double ring_density_per_m2 = 0.01;
  double semi_axis_min = 0.6, semi_axis_max = 1.6;  // m
  double tube_radius = 0.1;                          // m
  double center_z_min = 1.5, center_z_max = 3.0;     // m
};

// Straight walls (boxes) with gaps.
struct WallsConfig {
  double x_min = -40, x_max = 40, y_min = -20, y_max = 20;
  double z_max = 6.0;
  int count = 40;
  double length_min = 2.0, length_max = 8.0;   // m
  double thickness = 0.3;                      // m
  double height_min = 3.0, height_max = 8.0;   // m
  double min_spacing = 2.5;                    // m between wall surfaces
  double keep_out = 2.0;
  double start_x = -35, goal_x = 35, start_goal_y_range = 15.0, flight_z = 1.5;
  int max_attempts_per_wall = 400;
};

MapSpec generate_pillars(const PillarsConfig& config, std::uint64_t seed);
MapSpec generate_forest(const ForestConfig& config, std::uint64_t seed);
MapSpec generate_pillars_rings(const RingsConfig& config, std::uint64_t seed);
MapSpec generate_walls(const WallsConfig& config, std::uint64_t seed);

// By name ("pillars", "forest", "pillars+rings", "walls"), reading the matching section of
// `config` (sections: pillars, forest, rings, walls). Unknown names are an error listing them.
MapSpec generate_map(const std::string& generator, const Config& config, std::uint64_t seed);
std::vector<std::string> generator_names();

PillarsConfig read_pillars(const YAML::Node& node, const std::string& context);
ForestConfig read_forest(const YAML::Node& node, const std::string& context);
RingsConfig read_rings(const YAML::Node& node, const std::string& context);
WallsConfig read_walls(const YAML::Node& node, const std::string& context);

}  // namespace saga::world
