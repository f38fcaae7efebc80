#pragma once
// Map files. The YAML form is the exact description (doubles written round-trip exact);
// point clouds (PCD, PLY) are imported as PointCloudWorld.
#include <memory>
#include <string>

#include "saga/core/file_io.hpp"

#include "saga/world/map.hpp"
#include "saga/world/world.hpp"

namespace saga::world {

std::string map_to_yaml(const MapSpec& spec);
MapSpec map_from_yaml(const std::string& text, const std::string& source_name);
// Written atomically (temporary file + rename).
void save_map(const MapSpec& spec, const std::string& path);
MapSpec load_map(const std::string& path);

struct LoadedWorld {
  std::unique_ptr<World> world;
  // Present for YAML maps; for point clouds it holds the cloud's bounds and no obstacles.
  MapSpec spec;
  bool exact = false;  // true for YAML maps (exact geometry)
};

// By extension: .yaml/.yml (exact map), .pcd, .ply (point clouds, `voxel_m` voxels for rays).
LoadedWorld load_world(const std::string& path, double voxel_m = 0.1, bool ground = true);

}  // namespace saga::world
