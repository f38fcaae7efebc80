// saga map, saga render, and (until the flight demo exists) saga demo.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/sim/episode.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/clearance.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"
#include "saga/world/map_io.hpp"
#include "saga/world/point_cloud_io.hpp"
#include "saga/world/point_cloud_world.hpp"

namespace saga::cli {

namespace {

struct MapArgs {
  std::string generator = "pillars";
  std::uint64_t seed = 7;
  std::string out;
  std::string png;
  std::string pcd;
  double pcd_spacing_m = 0.1;
  double pixels_per_m = 10.0;
  bool stats = false;
  int stats_samples = 20000;
  ConfigOptions config;
};

struct RenderArgs {
  std::string map;
  std::string pose;
  std::string out;
  std::string preview;
  std::uint64_t noise_seed = 0;
  bool noise = false;
  double voxel_m = 0.1;
  ConfigOptions config;
};

void run_map(const MapArgs& a) {
  if (a.out.empty() && a.png.empty() && a.pcd.empty() && !a.stats)
    throw error("saga map: give --out MAP.yaml, --png MAP.png, --pcd MAP.pcd and/or --stats");
  const Config config = load_config(a.config);
  const world::MapSpec spec = world::generate_map(a.generator, config, a.seed);
  if (a.stats) {
    // Free = farther than the benchmark's collision distance from every obstacle.
    const double free_m = sim::read_episode_config(config).collision_distance_m;
    const world::ClearanceStats s = world::clearance_at_height(spec, spec.start.z(), a.stats_samples, a.seed, free_m);
    std::cout << "map: " << spec.obstacles.size() << " obstacles (" << a.generator << ", seed " << a.seed << "); at the "
              << "flight height z = " << spec.start.z() << " m, " << 100.0 * s.free / s.samples << "% of "
              << s.samples << " random points are free (> " << free_m << " m from obstacles); their distance to the "
              << "nearest obstacle, ground left out: mean " << s.mean_m << " m, median " << s.median_m << " m\n";
  }
  if (!a.out.empty()) {
    ensure_parent(a.out);
    world::save_map(spec, a.out);
    std::cout << "map: " << spec.obstacles.size() << " obstacles (" << a.generator << ", seed " << a.seed
              << ") -> " << a.out << "\n";
  }
  if (!a.png.empty()) {
    ensure_parent(a.png);
    world::TopViewOptions opt;
    opt.pixels_per_m = a.pixels_per_m;
    world::write_top_view(spec, a.png, opt);
    std::cout << "top view -> " << a.png << "\n";
  }
  if (!a.pcd.empty()) {
    ensure_parent(a.pcd);
    const auto cloud = world::sample_surface_points(world::GeometricWorld(spec), a.pcd_spacing_m);
    world::write_pcd(cloud, a.pcd, world::PcdEncoding::kBinary);
    std::cout << "surface point cloud (" << cloud.size() << " points, " << a.pcd_spacing_m << " m) -> " << a.pcd
              << "\n";
  }
}

void run_render(const RenderArgs& a) {
  const Config config = load_config(a.config);
  world::CameraConfig cam_cfg = world::read_camera(config);
  if (a.noise) cam_cfg.noise.enabled = true;
  const world::DepthCamera camera(cam_cfg);
  const world::LoadedWorld lw = world::load_world(a.map, a.voxel_m);
  const Pose pose = parse_pose_deg(a.pose);
  Rng rng(a.noise_seed);
  const auto t0 = std::chrono::steady_clock::now();
  const world::DepthImage img = camera.render(*lw.world, pose, &rng);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ensure_parent(a.out);
  world::write_depth_png_mm(img, a.out);
  int hits = 0;
  double nearest = 1e9;
  for (float d : img.depth)
    if (world::DepthImage::is_hit(d)) {
      ++hits;
      nearest = std::min(nearest, static_cast<double>(d));
    }
  std::cout << "depth " << img.width << "x" << img.height << " (16-bit PNG, millimetres, 0 = no hit) -> " << a.out
            << "\n  " << hits << " of " << img.depth.size() << " pixels hit";
  if (hits) std::cout << ", nearest " << nearest << " m";
  std::cout << "; rendered in " << ms << " ms\n";
  if (!a.preview.empty()) {
    ensure_parent(a.preview);
    world::write_depth_preview(img, cam_cfg.max_range_m, a.preview);
    std::cout << "preview -> " << a.preview << "\n";
  }
}

}  // namespace

void register_map(CLI::App& app) {
  auto args = std::make_shared<MapArgs>();
  auto* cmd = app.add_subcommand("map", "generate a seeded map; save it (YAML) and/or draw its top view (PNG)");
  std::string names;
  for (const auto& n : world::generator_names()) names += (names.empty() ? "" : ", ") + n;
  cmd->add_option("--generator", args->generator, "one of: " + names)->capture_default_str();
  cmd->add_option("--seed", args->seed, "random seed (same seed, same map)")->capture_default_str()->check(seed_check());
  cmd->add_option("--out", args->out, "map file to write (.yaml)");
  cmd->add_option("--png", args->png, "top view to write (.png)");
  cmd->add_option("--pixels-per-m", args->pixels_per_m, "top view scale")->capture_default_str()->check(CLI::Range(0.1, 200.0));
  cmd->add_option("--pcd", args->pcd, "obstacle surfaces as a binary PCD point cloud (as ROS mapping tools use)");
  cmd->add_option("--pcd-spacing", args->pcd_spacing_m, "point spacing of --pcd (m)")->capture_default_str()->check(CLI::Range(0.01, 10.0));
  cmd->add_flag("--stats", args->stats, "print the clutter: distance from random free points at the flight height to the nearest obstacle");
  cmd->add_option("--stats-samples", args->stats_samples, "random points for --stats")->capture_default_str()->check(CLI::Range(1, 100000000));
  add_config_options(*cmd, args->config);
  cmd->callback([args]() { run_map(*args); });
}

void register_render(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render", "render a depth image from a pose in a map (.yaml, .pcd or .ply)");
  cmd->add_option("--map", args->map, "map file: saga .yaml, or a .pcd/.ply point cloud")->required();
  cmd->add_option("--pose", args->pose, "X,Y,Z,YAW[,PITCH,ROLL]: metres and degrees, body frame x forward")->required();
  cmd->add_option("--out", args->out, "16-bit PNG of z-depth in millimetres (0 = no hit)")->required();
  cmd->add_option("--preview", args->preview, "colour-mapped preview PNG");
  cmd->add_flag("--noise", args->noise, "apply the camera noise model (camera.noise; camera.stereo applies when enabled)");
  cmd->add_option("--noise-seed", args->noise_seed, "seed of the noise model")->capture_default_str();
  cmd->add_option("--voxel", args->voxel_m, "voxel size for point-cloud maps (m)")->capture_default_str()->check(CLI::Range(0.01, 10.0));
  add_config_options(*cmd, args->config);
  cmd->callback([args]() { run_render(*args); });
}

}  // namespace saga::cli
