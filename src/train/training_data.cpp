// The two sources of a run's batches (training_data.hpp's TrainingData): a saga dataset folder
// and the map bank; a rank's share of them.
#include "training_data.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <deque>
#include <numeric>
#include <string>
#include <vector>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/world/image_io.hpp"

namespace saga::train::detail {

std::int64_t usable_samples(const Dataset& ds, const TrainConfig& tc) {
  return tc.max_samples > 0 ? std::min(tc.max_samples, ds.size()) : ds.size();
}

std::vector<std::int64_t> Share::of(const std::vector<std::int64_t>& samples) const {
  if (count == 1) return samples;
  std::vector<std::int64_t> mine;
  for (size_t i = static_cast<size_t>(index); i < samples.size(); i += static_cast<size_t>(count)) mine.push_back(samples[i]);
  return mine;
}


std::vector<world::MapSpec> TrainingData::closed_loop_maps(int, int, std::vector<int>&) const {
  throw error(kClosedLoopNeedsTheBank);
}
void TrainingData::add_round(ClosedLoopRound, const ClosedLoopConfig&) {
  throw error(kClosedLoopNeedsTheBank);
}

namespace {

// saga dataset's folder: the run's validation split of it, shuffled anew every epoch.
class DatasetData final : public TrainingData {
 public:
  DatasetData(const std::string& dir, const TrainConfig& tc)
      : ds_(Dataset::open(dir, {}, tc.depth_store ? DepthSource::kStore : DepthSource::kPng)),
        split_(split_samples(usable_samples(ds_, tc), tc)),
        bank_(std::make_shared<const EsdfBank>(ds_.esdfs(), tc.fused)),
        dir_(dir) {}
  int width() const override { return ds_.width(); }
  int height() const override { return ds_.height(); }
  double max_range_m() const override { return ds_.max_range_m(); }
  std::int64_t train_samples() const override { return static_cast<std::int64_t>(split_.train.size()); }

  Batch batch(int epoch, std::int64_t step, const model::ModelConfig& mc, const TrainConfig& tc,
              const AugmentConfig& aug, const Share& share) override {
    if (epoch != order_epoch_) {  // the epoch's order: the training split shuffled by its seed
      order_ = split_.train;
      Rng rng(derive_seed(tc.seed, 100 + static_cast<std::uint64_t>(epoch)));
      for (std::int64_t i = static_cast<std::int64_t>(order_.size()) - 1; i > 0; --i)
        std::swap(order_[i], order_[rng.below(static_cast<std::uint64_t>(i + 1))]);
      order_epoch_ = epoch;
    }
    const std::uint64_t aug_seed = derive_seed(tc.seed, 10000 + static_cast<std::uint64_t>(epoch));
    Batch b = make_batch(ds_, order_, step * tc.batch_size + share.first(tc.batch_size), share.size(tc.batch_size),
                         aug_seed, mc, aug, /*sensed_depth=*/true);
    b.esdf = bank_;
    return b;
  }

  Averages validate(model::PlannerNet& net, const model::ModelConfig& mc, const TrainConfig& tc, const CostWeights& w,
                    const AugmentConfig& aug, const Share& share) override {
    return evaluate_on(net, ds_, share.of(split_.val), bank_, mc, tc, w, aug);
  }

  void describe(YAML::Emitter& meta) const override {
    meta << YAML::Key << "dataset" << YAML::Value << dir_;
    meta << YAML::Key << "dataset_samples" << YAML::Value << static_cast<std::int64_t>(split_.train.size() + split_.val.size());
    meta << YAML::Key << "dataset_map_seeds" << YAML::Value << YAML::Flow << ds_.map_seeds();
  }
  std::string objective_yaml() const override { return ""; }

 private:
  Dataset ds_;
  Split split_;
  std::shared_ptr<const EsdfBank> bank_;
  std::string dir_;
  int order_epoch_ = -1;
  std::vector<std::int64_t> order_;
};

// The map bank: its groups of maps loaded as the steps come to them.
class BankData final : public TrainingData {
 public:
  BankData(const BankConfig& bank, const DatasetConfig& geometry, const world::CameraConfig& camera,
           const TrainConfig& tc, bool training)
      : bank_(bank, geometry, camera, tc.seed, tc.fused, tc.depth_store ? DepthSource::kStore : DepthSource::kPng),
        camera_(camera),
        tc_(tc) {
    if (tc.max_samples > 0)
      throw error("train.max_samples (", tc.max_samples, ") limits a dataset (--data); the map bank's epoch is "
                  "bank.samples_per_epoch");
    if (bank.samples_per_epoch < tc.batch_size)
      throw error("bank.samples_per_epoch (", bank.samples_per_epoch, ") is less than one batch of ", tc.batch_size);
    bank_.prepare(training);  // saga train makes it first, with its progress shown
  }
  int width() const override { return camera_.intrinsics.width; }
  int height() const override { return camera_.intrinsics.height; }
  double max_range_m() const override { return camera_.max_range_m; }
  std::int64_t train_samples() const override { return bank_.config().samples_per_epoch; }
  std::int64_t steps() const { return train_samples() / tc_.batch_size; }

  Batch batch(int epoch, std::int64_t step, const model::ModelConfig& mc, const TrainConfig& tc,
              const AugmentConfig& aug, const Share& share) override {
    const int g = bank_.group_of_step(step, steps());
    const auto group = bank_.group(epoch, g);
    const std::int64_t local = step - bank_.first_step_of_group(g, steps());
    const std::int64_t n = static_cast<std::int64_t>(group->order.size());
    const int first = share.first(tc.batch_size), count = share.size(tc.batch_size);
    Batch b = allocate_batch(count, height(), width());
    b.esdf = group->esdf;
    b.keep = group;
    if (!pool_.empty()) {  // the group's maps, then the flown rounds' (built once per group visit)
      if (combined_epoch_ != epoch || combined_g_ != g || !combined_) {
        combined_ = std::make_shared<const EsdfBank>(*group->esdf, *pool_esdf_);
        combined_epoch_ = epoch;
        combined_g_ = g;
      }
      b.esdf = combined_;
    }
    std::vector<float> flown_depth;
    for (int k = first; k < first + count; ++k) {
      const int slot = k - first;
      if (!pool_.empty()) {  // no draw at all without flown states: the batches stay as before
        Rng pick(derive_seed(bank_.sample_seed(epoch, step, k), 0x666c6f776e));
        if (pick.bernoulli(share_)) {
          const Pooled& p = pool_[static_cast<size_t>(pick.below(pool_.size()))];
          flown_depth.resize(p.state->depth_mm.size());
          std::transform(p.state->depth_mm.begin(), p.state->depth_mm.end(), flown_depth.begin(),
                         world::depth_from_millimetres);
          sense_depth(flown_depth, width(), height(), aug, bank_.sample_seed(epoch, step, k));
          fill_slot(b, slot, flown_depth.data(), p.state->pose, p.state->motion, group->esdf->size() + p.map, mc);
          continue;
        }
      }
      Sample s = group->data->sample(group->order[static_cast<size_t>((local * tc.batch_size + k) % n)]);
      const std::uint64_t seed = bank_.sample_seed(epoch, step, k);
      Rng rng(seed);
      sense_depth(s.depth, width(), height(), aug, seed);
      fill_slot(b, slot, s.depth.data(), s.pose, draw_motion(rng, s.pose, mc.limits, aug), s.map, mc);
    }
    return b;
  }

  std::vector<world::MapSpec> closed_loop_maps(int epoch, int count, std::vector<int>& indices) const override {
    const int n = bank_.config().train_maps;
    if (count > n) throw error("closed_loop.maps (", count, ") is more than the bank's ", n, " training maps");
    std::vector<int> all(static_cast<size_t>(n));
    std::iota(all.begin(), all.end(), 0);
    Rng rng(derive_seed(tc_.seed, 0x636c6f73 + static_cast<std::uint64_t>(epoch)));
    for (int i = 0; i < count; ++i)
      std::swap(all[static_cast<size_t>(i)], all[static_cast<size_t>(i) + rng.below(static_cast<std::uint64_t>(n - i))]);
    indices.assign(all.begin(), all.begin() + count);
    std::vector<world::MapSpec> specs;
    for (int k : indices) specs.push_back(make_map(bank_.train_maps(), bank_.train_plan(k)));
    return specs;
  }

  void add_round(ClosedLoopRound round, const ClosedLoopConfig& loop) override {
    if (round.width != width() || round.height != height())
      throw error("closed-loop round of epoch ", round.epoch, " has ", round.width, "x", round.height,
                  " depth images, the bank's camera ", width(), "x", height());
    Round r;
    r.esdf = std::make_shared<const EsdfBank>(Dataset::open(bank_.train_dir(), round.maps).esdfs(), tc_.fused);
    r.round = std::move(round);
    rounds_.push_back(std::move(r));
    while (static_cast<int>(rounds_.size()) > loop.rounds_kept) rounds_.pop_front();
    share_ = loop.share;
    pool_.clear();
    pool_esdf_.reset();
    int offset = 0;
    for (const Round& k : rounds_) {
      pool_esdf_ = pool_esdf_ ? std::make_shared<const EsdfBank>(*pool_esdf_, *k.esdf) : k.esdf;
      for (const FlownState& s : k.round.states) pool_.push_back({&s, offset + s.map});
      offset += k.esdf->size();
    }
    combined_.reset();
  }

  Averages validate(model::PlannerNet& net, const model::ModelConfig& mc, const TrainConfig& tc, const CostWeights& w,
                    const AugmentConfig& aug, const Share& share) override {
    const auto val = bank_.validation();
    std::vector<std::int64_t> samples(static_cast<size_t>(val->size()));
    for (std::int64_t i = 0; i < val->size(); ++i) samples[static_cast<size_t>(i)] = i;
    TrainConfig fixed = tc;  // the validation's motion states: the same for every training seed
    fixed.seed = bank_.config().val_seed;
    return evaluate_on(net, *val, share.of(samples), bank_.validation_esdf(), mc, fixed, w, aug);
  }

  void describe(YAML::Emitter& meta) const override {
    const BankConfig& c = bank_.config();
    meta << YAML::Key << "dataset" << YAML::Value << "map bank";
    meta << YAML::Key << "bank_dirs" << YAML::Value << YAML::Flow << std::vector<std::string>{bank_.train_dir(), bank_.val_dir()};
    meta << YAML::Key << "bank" << YAML::Value << YAML::Load(objective_yaml());
    std::vector<std::uint64_t> train, val;
    for (int k = 0; k < c.train_maps; ++k) train.push_back(bank_.train_plan(k).generator_seed);
    for (int k = 0; k < c.val_maps; ++k) val.push_back(bank_.val_plan(k).generator_seed);
    meta << YAML::Key << "bank_train_map_seeds" << YAML::Value << YAML::Flow << train;
    meta << YAML::Key << "bank_val_map_seeds" << YAML::Value << YAML::Flow << val;
  }

  std::string objective_yaml() const override {
    const BankConfig& c = bank_.config();
    const DatasetConfig& g = bank_.train_maps();
    YAML::Emitter e;
    e.SetDoublePrecision(17);
    e << YAML::BeginMap;
    e << YAML::Key << "train_maps" << YAML::Value << c.train_maps;
    e << YAML::Key << "samples_per_map" << YAML::Value << c.samples_per_map;
    e << YAML::Key << "val_maps" << YAML::Value << c.val_maps;
    e << YAML::Key << "maps_per_epoch" << YAML::Value << c.maps_per_epoch;
    e << YAML::Key << "maps_resident" << YAML::Value << c.maps_resident;
    e << YAML::Key << "samples_per_epoch" << YAML::Value << c.samples_per_epoch;
    e << YAML::Key << "val_samples_per_map" << YAML::Value << c.val_samples_per_map;
    e << YAML::Key << "val_seed" << YAML::Value << c.val_seed;
    e << YAML::Key << "pillar_density" << YAML::Value << YAML::Flow << std::vector<double>{c.pillar_density_min, c.pillar_density_max};
    e << YAML::Key << "forest_density" << YAML::Value << YAML::Flow << std::vector<double>{c.forest_density_min, c.forest_density_max};
    e << YAML::Key << "forest_fraction" << YAML::Value << c.forest_fraction;
    e << YAML::Key << "map_size_m" << YAML::Value << YAML::Flow << std::vector<double>{g.map_size_x_m, g.map_size_y_m, g.z_max_m};
    e << YAML::Key << "pose_margin_m" << YAML::Value << g.pose_margin_m;
    e << YAML::Key << "pose_z_m" << YAML::Value << YAML::Flow << std::vector<double>{g.pose_z_min_m, g.pose_z_max_m};
    e << YAML::Key << "min_clearance_m" << YAML::Value << g.min_clearance_m;
    e << YAML::Key << "attitude_sigma_deg" << YAML::Value << g.attitude_sigma_deg;
    e << YAML::Key << "esdf_resolution_m" << YAML::Value << g.esdf_resolution_m;
    e << YAML::Key << "esdf_above_m" << YAML::Value << g.esdf_above_m;
    const auto& cam = camera_;
    e << YAML::Key << "camera" << YAML::Value << YAML::Flow
      << std::vector<double>{static_cast<double>(cam.intrinsics.width), static_cast<double>(cam.intrinsics.height),
                             cam.intrinsics.hfov_deg, cam.max_range_m, cam.pitch_deg};
    e << YAML::EndMap;
    return e.c_str();
  }

 private:
  MapBank bank_;
  world::CameraConfig camera_;
  TrainConfig tc_;
  // Closed-loop training: the kept rounds, their states with their maps' index in pool_esdf_, and
  // the bank of the current group's maps followed by pool_esdf_'s.
  struct Round {
    ClosedLoopRound round;
    std::shared_ptr<const EsdfBank> esdf;  // of round.maps
  };
  struct Pooled {
    const FlownState* state;
    int map;  // in pool_esdf_
  };
  std::deque<Round> rounds_;
  std::vector<Pooled> pool_;
  std::shared_ptr<const EsdfBank> pool_esdf_;
  double share_ = 0.0;
  std::shared_ptr<const EsdfBank> combined_;
  int combined_epoch_ = -1, combined_g_ = -1;
};

}  // namespace

std::unique_ptr<TrainingData> open_dataset_data(const std::string& dir, const TrainConfig& tc) {
  return std::make_unique<DatasetData>(dir, tc);
}

std::unique_ptr<TrainingData> open_bank_data(const BankConfig& bank, const DatasetConfig& geometry,
                                             const world::CameraConfig& camera, const TrainConfig& tc, bool training) {
  return std::make_unique<BankData>(bank, geometry, camera, tc, training);
}

}  // namespace saga::train::detail
