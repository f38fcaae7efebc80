#pragma once
// Where a run's batches come from (a dataset on disk, saga dataset --data, or the map bank), and
// one rank's share of them. Internal to saga::train.
#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "saga/model/networks.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/closed_loop.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/map_bank.hpp"
#include "saga/train/trainer.hpp"
#include "batch.hpp"
#include "evaluation.hpp"

namespace saga::train::detail {

// The samples a run uses: the first max_samples of the dataset (all when 0).
std::int64_t usable_samples(const Dataset& ds, const TrainConfig& tc);

// What closed-loop training on a dataset (--data) is refused with.
inline constexpr const char* kClosedLoopNeedsTheBank =
    "closed-loop training (closed_loop.share > 0) flies the map bank's maps: train without --data";

// One rank's part of a data-parallel run (saga/train/distributed.hpp): of every global batch the
// slots [index * B / count, (index + 1) * B / count), of the validation samples every count-th
// from index. {0, 1}: everything (one process).
struct Share {
  int index = 0, count = 1;
  int first(int batch) const { return index * batch / count; }
  int size(int batch) const { return (index + 1) * batch / count - first(batch); }
  std::vector<std::int64_t> of(const std::vector<std::int64_t>& samples) const;
};

// Where a run's batches come from: a dataset on disk (saga dataset, --data) or the map bank.
class TrainingData {
 public:
  virtual ~TrainingData() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual double max_range_m() const = 0;
  virtual std::int64_t train_samples() const = 0;  // per epoch
  // The batch of step `step` of epoch `epoch`: the same for the same arguments, whatever was
  // asked before (a resumed run gets what an uninterrupted one did). Called from the loader thread.
  // `share`: this rank's slots of that batch (their samples and draws those of the whole batch).
  virtual Batch batch(int epoch, std::int64_t step, const model::ModelConfig& mc, const TrainConfig& tc,
                      const AugmentConfig& aug, const Share& share = {}) = 0;
  // The held-out losses and measure (of this rank's share of the samples).
  virtual Averages validate(model::PlannerNet& net, const model::ModelConfig& mc, const TrainConfig& tc,
                            const CostWeights& w, const AugmentConfig& aug, const Share& share = {}) = 0;
  // The manifest's lines on the data (a YAML map's entries).
  virtual void describe(YAML::Emitter& out) const = 0;
  // What a checkpoint must have been trained on too ("" for a dataset, as before the bank).
  virtual std::string objective_yaml() const = 0;

  // Closed-loop training (saga/train/closed_loop.hpp), the map bank's only: the `count` training
  // maps round `epoch` flies (a seeded draw; their bank indices into `indices`), and a flown
  // round to mix into the batches from now on at `loop.share` (the last loop.rounds_kept rounds).
  // Not called while a loader runs.
  virtual std::vector<world::MapSpec> closed_loop_maps(int epoch, int count, std::vector<int>& indices) const;
  virtual void add_round(ClosedLoopRound round, const ClosedLoopConfig& loop);
};

std::unique_ptr<TrainingData> open_dataset_data(const std::string& dir, const TrainConfig& tc);
// `training`: the training maps are made too, where they are not yet (only the validation maps otherwise).
std::unique_ptr<TrainingData> open_bank_data(const BankConfig& bank, const DatasetConfig& geometry,
                                             const world::CameraConfig& camera, const TrainConfig& tc, bool training);

}  // namespace saga::train::detail
