// The maps of datasets and of the map bank (saga/train/dataset.hpp): what map m is, its obstacles,
// its ESDF and the poses drawn in it.
#include <string>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/train/dataset.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::train {

MapPlan plan_map(const DatasetConfig& c, int m) {
  Rng rng(derive_seed(c.seed, static_cast<std::uint64_t>(m)));
  MapPlan p;
  const bool forest = rng.uniform() < c.forest_fraction;
  p.generator = forest ? "forest" : "pillars";
  p.density = forest ? rng.uniform(c.forest_density_min, c.forest_density_max)
                     : rng.uniform(c.pillar_density_min, c.pillar_density_max);
  p.generator_seed = rng.next_u64();
  p.pose_seed = rng.next_u64();
  return p;
}

world::MapSpec make_map(const DatasetConfig& c, const MapPlan& p) {
  const double hx = 0.5 * c.map_size_x_m, hy = 0.5 * c.map_size_y_m;
  if (p.generator == "forest") {
    world::ForestConfig f;
    f.x_min = -hx, f.x_max = hx, f.y_min = -hy, f.y_max = hy, f.z_max = c.z_max_m;
    f.start_x = -hx + 3, f.goal_x = hx - 3, f.start_goal_y_range = 0.0;
    f.density_per_m2 = p.density;
    return world::generate_forest(f, p.generator_seed);
  }
  world::PillarsConfig f;
  f.x_min = -hx, f.x_max = hx, f.y_min = -hy, f.y_max = hy, f.z_max = c.z_max_m;
  f.start_x = -hx + 3, f.goal_x = hx - 3, f.start_goal_y_range = 0.0;
  f.density_per_m2 = p.density;
  f.surround_m = 0.0;  // training maps: the poses stay inside
  return world::generate_pillars(f, p.generator_seed);
}

world::EsdfGrid build_training_esdf(const DatasetConfig& c, const world::GeometricWorld& world) {
  world::EsdfConfig ec;
  ec.resolution_m = c.esdf_resolution_m;
  ec.threads = 1;  // maps are built in parallel, or beside training
  world::Aabb region = world.bounds();
  region.min -= Vec3(ec.margin_m, ec.margin_m, ec.z_margin_m);
  region.max += Vec3(ec.margin_m, ec.margin_m, c.esdf_above_m);
  return world::EsdfGrid::build(world, region, ec);
}

Pose draw_training_pose(const DatasetConfig& c, const world::MapSpec& spec, const world::World& world, Rng& rng,
                        const std::string& what) {
  const auto& b = spec.bounds;
  for (int tries = 0; tries < 100000; ++tries) {
    Pose pose;
    // One draw a statement, z, y, then x: GCC's order of the once-unsequenced arguments, so
    // that the map bank and the datasets made since are made again by either compiler.
    const double z = rng.uniform(c.pose_z_min_m, c.pose_z_max_m);
    const double y = rng.uniform(b.min.y() + c.pose_margin_m, b.max.y() - c.pose_margin_m);
    const double x = rng.uniform(b.min.x() + c.pose_margin_m, b.max.x() - c.pose_margin_m);
    pose.position = Vec3(x, y, z);
    pose.yaw_rad = rng.uniform(-kPi, kPi);
    pose.pitch_rad = rng.normal(0.0, deg2rad(c.attitude_sigma_deg));
    pose.roll_rad = rng.normal(0.0, deg2rad(c.attitude_sigma_deg));
    if (world.distance(pose.position) >= c.min_clearance_m) return pose;
  }
  throw error(what, ": no pose with ", c.min_clearance_m, " m clearance in 100000 tries (map too dense?)");
}

}  // namespace saga::train
