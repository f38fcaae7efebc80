#pragma once
// The training map bank: many seeded maps, visited a few at a time, so that training sees far
// more maps than one dataset held in memory, and a fixed validation set on maps that no training
// map shares a seed with.
//
//   training maps   = saga dataset of seed derive_seed(train.seed, kTrainMapStream), bank.train_maps maps
//   validation maps = saga dataset of seed derive_seed(bank.val_seed, kValMapStream), bank.val_maps maps
// with the bank's densities and the dataset section's geometry, generated once into bank.dir
// (resumable, as saga dataset). Epoch e visits maps_per_epoch training maps, walking a seeded
// permutation of the bank, in groups of maps_resident: the batches of one stretch of the epoch mix
// the samples of one group (a seeded permutation of them, the motion states drawn anew each
// visit), whose ESDFs and images are in memory while the next group is loaded on a background
// thread. A batch is a pure function of (train.seed, epoch, step): same seed, same batches,
// whatever the thread timing, and a resumed run draws exactly what an uninterrupted one would.
//
// Why on disk and not rendered per step: on the bank's 60 x 60 m maps one sample (a pose and its
// depth) renders in 1.4 ms on one core of the 2-core machine (BM_TrainingSample/render), so
// the 1,250 samples/s of the training target would take 1.8 cores from the network; decoding its
// stored PNG takes a fraction of that (BM_TrainingSample/decode) and building a map's ESDF 1.6 s.
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/random.hpp"
#include "saga/train/dataset.hpp"
#include "saga/world/camera.hpp"

namespace saga::train {

class EsdfBank;  // saga/train/cost.hpp

struct BankConfig {
  std::string dir = "data/bank";    // train-SEED/ and val-SEED/ datasets inside, made on first use
  int train_maps = 200;
  int val_maps = 20;
  int samples_per_map = 2250;       // stored poses per training map (40 maps x 2250 = one epoch)
  int maps_per_epoch = 40;          // training maps an epoch visits (the bank is walked across epochs)
  int maps_resident = 8;            // maps whose samples a stretch of batches mixes
  std::int64_t samples_per_epoch = 90000;  // the paper's epoch (YOPO's 90k training samples)
  int val_samples_per_map = 200;    // validation poses per validation map
  std::uint64_t val_seed = 1000003;  // the validation maps: the same for every training seed
  // The maps (the rest of their geometry is the dataset section's): pillars over the benchmark's
  // density range, forests as the dataset's.
  double pillar_density_min = 0.04, pillar_density_max = 0.125;
  double forest_density_min = 0.04, forest_density_max = 0.12;
  double forest_fraction = 0.5;
};

// bank: section. The maps' geometry (size, poses, clearance, ESDF) is the dataset: section's;
// their densities, count and seed the bank's (MapBank applies them).
BankConfig read_bank_config(const Config& config);
DatasetConfig bank_geometry(const Config& config);

constexpr std::uint64_t kTrainMapStream = 0x7261696E;  // "rain"
constexpr std::uint64_t kValMapStream = 0x76616C;      // "val"

// Maps of the bank in memory: their samples and ESDFs (map index i of a batch = maps[i]).
struct MapGroup {
  std::vector<int> maps;          // training map indices
  std::unique_ptr<Dataset> data;  // those maps only
  std::shared_ptr<const EsdfBank> esdf;
  std::vector<std::int64_t> order;  // this visit's seeded permutation of data's samples
};

class MapBank {
 public:
  // `fused`: the groups' EsdfBanks sample by the fused loop (TrainConfig::fused); `depth`: where
  // the groups' and the validation's samples read their depth (TrainConfig::depth_store).
  MapBank(const BankConfig& bank, const DatasetConfig& geometry, const world::CameraConfig& camera,
          std::uint64_t train_seed, bool fused = true, DepthSource depth = DepthSource::kPng);
  ~MapBank();

  const BankConfig& config() const { return bank_; }
  const DatasetConfig& train_maps() const { return train_; }  // .seed: the training maps'
  const DatasetConfig& val_maps() const { return val_; }      // .seed: the validation maps'
  MapPlan train_plan(int k) const { return plan_map(train_, k); }
  MapPlan val_plan(int k) const { return plan_map(val_, k); }
  std::string train_dir() const;
  std::string val_dir() const;

  // Generates (or completes) the validation dataset and, with `training`, the training one in
  // bank.dir; one already complete is left as it is; a folder made with another configuration is
  // an error, never overwritten.
  void prepare(bool training = true,
               const std::function<void(const std::string& what, const DatasetProgress&)>& progress = {}) const;

  // The training maps epoch `epoch` visits, in order; group g is entries [g R, (g + 1) R).
  std::vector<int> epoch_maps(int epoch) const;
  int groups_per_epoch() const;
  // The group of step `step` of an epoch of `steps` steps, and its first step.
  int group_of_step(std::int64_t step, std::int64_t steps) const;
  std::int64_t first_step_of_group(int g, std::int64_t steps) const;
  // Group g of epoch e, loaded now or taken from the background load; the load of the group
  // after it starts in the background. Thread-safe; at most two groups are held.
  std::shared_ptr<const MapGroup> group(int epoch, int g);

  // The validation maps, loaded once (held while the bank lives).
  std::shared_ptr<const Dataset> validation();
  std::shared_ptr<const EsdfBank> validation_esdf();

  // The seed of the motion state of sample `slot` of step `step` of epoch `epoch`.
  std::uint64_t sample_seed(int epoch, std::int64_t step, int slot) const;

 private:
  std::shared_ptr<const MapGroup> load_group(int epoch, int g) const;

  BankConfig bank_;
  DatasetConfig train_, val_;
  world::CameraConfig camera_;
  std::uint64_t seed_;
  bool fused_;
  DepthSource depth_;
  std::vector<int> order_;  // seeded permutation of the training maps
  std::mutex mutex_;
  struct Held {
    int epoch = -1, g = -1;
    std::shared_ptr<const MapGroup> group;
  } current_;
  int next_epoch_ = -1, next_g_ = -1;
  std::future<std::shared_ptr<const MapGroup>> next_;
  std::shared_ptr<const Dataset> validation_;
  std::shared_ptr<const EsdfBank> validation_esdf_;
};

}  // namespace saga::train
