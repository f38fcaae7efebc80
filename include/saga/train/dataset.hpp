#pragma once
// Training data: random maps from the world generators, random collision-free poses with
// roll/pitch noise, the depth each pose sees, and each map's ESDF (YOPO's, docs/reference.md).
//
// Layout of a dataset folder:
//   manifest.yaml            what was generated and how (written last)
//   maps/map_NNNN.yaml       the exact map        maps/map_NNNN.esdf   its ESDF
//   samples/map_NNNN.bin     the map's samples: poses + 16-bit PNG depth (mm), written atomically
//   depth/map_NNNN.u16       its depth store (opened with DepthSource::kStore): every sample's
//                            millimetres uncompressed, made once from the sample file
// Generation is deterministic for a seed (maps are seeded independently and may be built in
// parallel) and resumable: maps whose sample file exists are kept.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/random.hpp"
#include "saga/core/types.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/esdf.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/map.hpp"

namespace saga::train {

struct DatasetConfig {
  int maps = 10;
  int samples_per_map = 10000;
  std::uint64_t seed = 1;
  double map_size_x_m = 60.0, map_size_y_m = 60.0;  // YOPO: 60 x 60 m maps
  double z_max_m = 6.0;
  double pillar_density_min = 0.06, pillar_density_max = 0.2;  // per m^2, drawn per map
  double forest_density_min = 0.04, forest_density_max = 0.12;
  double forest_fraction = 0.5;        // share of maps that are forests (alternating)
  // Poses: x, y uniform at least pose_margin_m inside the map (YOPO: the central 40 x 40 m of a
  // 60 x 60 m map), z uniform in [pose_z_min_m, pose_z_max_m].
  double pose_margin_m = 10.0;
  double pose_z_min_m = 0.5, pose_z_max_m = 4.0;
  double min_clearance_m = 0.5;
  double attitude_sigma_deg = 10.0;    // roll and pitch ~ N(0, sigma^2), yaw uniform
  double esdf_resolution_m = 0.2;
  // The ESDF extends this far above the map (YOPO's map_expand_max: 6 m); lookups beyond the
  // grid are clamped onto it, so the training cost has no ceiling.
  double esdf_above_m = 6.0;
  int png_compression = 3;
  int threads = 0;                     // 0 = all cores
};

DatasetConfig read_dataset_config(const Config& config);

// Map m of a dataset (or of the training map bank, saga/train/map_bank.hpp): its generator and
// density drawn from derive_seed(config.seed, m), the seeds of its obstacles and of its poses.
struct MapPlan {
  std::string generator;  // "pillars" or "forest"
  double density = 0.0;   // per m^2
  std::uint64_t generator_seed = 0;
  std::uint64_t pose_seed = 0;
};
MapPlan plan_map(const DatasetConfig& config, int m);
world::MapSpec make_map(const DatasetConfig& config, const MapPlan& plan);
// The map's ESDF over its bounds, esdf_above_m above them, at esdf_resolution_m, on one thread.
world::EsdfGrid build_training_esdf(const DatasetConfig& config, const world::GeometricWorld& world);
// A pose in the central region of the map with min_clearance_m to every obstacle, by rejection;
// throws saga::Error naming `what` when 100,000 tries find none.
Pose draw_training_pose(const DatasetConfig& config, const world::MapSpec& spec, const world::World& world, Rng& rng,
                        const std::string& what);

struct DatasetProgress {
  int maps_done = 0, maps_total = 0;
  std::int64_t samples_done = 0, samples_total = 0;
  double elapsed_s = 0.0;
};

struct DatasetSummary {
  std::int64_t samples = 0;
  std::int64_t bytes = 0;
  double seconds = 0.0;
  int maps_reused = 0;  // kept from an interrupted run
};

// Writes (or completes) the dataset in `dir`. A folder holding a dataset of another config is
// an error, never overwritten.
DatasetSummary generate_dataset(const DatasetConfig& config, const world::CameraConfig& camera, const std::string& dir,
                                const std::function<void(const DatasetProgress&)>& progress = {});

// Whether `dir` holds the whole dataset of `config` (its manifest, written last, is there);
// throws saga::Error when the folder holds a dataset of another configuration.
bool dataset_complete(const DatasetConfig& config, const world::CameraConfig& camera, const std::string& dir);

struct Sample {
  int map = 0;
  Pose pose;
  std::vector<float> depth;  // metres, +inf for no return
};

// Where Dataset::sample reads a sample's depth: its PNG, decoded at every call (the sample files
// alone), or the map's depth store (depth/NAME.u16: the same millimetres uncompressed, 2 bytes a
// pixel, memory-mapped), made from the sample file where it is missing. Both give the same
// floats; the store spends disk (2 bytes a pixel: 13.8 GB for the map bank) to spend no CPU on
// decoding while training.
enum class DepthSource { kPng, kStore };

class Dataset {
 public:
  // Reads the manifest, every map's ESDF and the compressed samples into memory; with `maps`,
  // only those maps (by their index in the manifest), which then count from 0 in that order.
  // With DepthSource::kStore, a store that is not one, is damaged or belongs to another sample
  // file is refused by name (delete it to have it made again); a missing one is written
  // atomically.
  static Dataset open(const std::string& dir, const std::vector<int>& maps = {}, DepthSource depth = DepthSource::kPng);

  std::int64_t size() const { return static_cast<std::int64_t>(index_.size()); }
  int map_count() const { return static_cast<int>(esdfs_.size()); }
  int width() const { return width_; }
  int height() const { return height_; }
  double max_range_m() const { return max_range_m_; }
  const std::vector<world::EsdfGrid>& esdfs() const { return esdfs_; }
  std::vector<std::uint64_t> map_seeds() const { return map_seeds_; }
  // Sample i's pose and depth: decoded, or read from the depth store (thread-safe).
  Sample sample(std::int64_t i) const;
  DepthSource depth_source() const { return stores_.empty() ? DepthSource::kPng : DepthSource::kStore; }
  const std::string& manifest_yaml() const { return manifest_; }

 private:
  struct Entry {
    int map;
    Pose pose;
    std::size_t offset, size;  // into blob_[map] (a PNG), or stores_[map] (sample k of the map: offset k)
  };
  class Store;  // a map's depth store, memory-mapped
  std::vector<world::EsdfGrid> esdfs_;
  std::vector<std::string> blobs_;              // DepthSource::kPng: the sample files
  std::vector<std::shared_ptr<const Store>> stores_;  // DepthSource::kStore
  std::vector<Entry> index_;
  std::vector<std::uint64_t> map_seeds_;
  int width_ = 0, height_ = 0;
  double max_range_m_ = 20.0;
  std::string manifest_;
};

}  // namespace saga::train
