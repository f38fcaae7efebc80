#pragma once
// The parts of a training run (saga/train/trainer.hpp) that score_model shares: batches and their
// background loader, the loss averages and log rows, the validation split and its evaluation, the
// objective text and the checkpoint. Internal to saga::train.
#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "saga/model/networks.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/closed_loop.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/map_bank.hpp"
#include "saga/train/trainer.hpp"

namespace saga::train::detail {

// One batch: the network's inputs and the cost's, and the ESDFs its map indices refer to.
struct Batch {
  torch::Tensor depth, obs;
  CostInputs in;
  std::shared_ptr<const EsdfBank> esdf;
  std::shared_ptr<const void> keep;  // what else the batch's maps need alive
};

// An empty batch of `count` samples of H x W depth.
Batch allocate_batch(int count, int height, int width);
// Slot k of `b`: the depth (metres) as the network sees it, the observation and the cost's inputs.
void fill_slot(Batch& b, int k, const float* depth_m, const Pose& pose, const MotionSample& m, std::int64_t map_index,
               const model::ModelConfig& mc);

// Samples order[first, first + count) with their motion states drawn from `aug_seed`;
// `sensed_depth` (training batches): their depth through the stereo model at aug.stereo_share.
Batch make_batch(const Dataset& ds, const std::vector<std::int64_t>& order, std::int64_t first, int count,
                 std::uint64_t aug_seed, const model::ModelConfig& mc, const AugmentConfig& aug,
                 bool sensed_depth = false);

// Background producer of the batches of one epoch, so that decoding overlaps the network.
class Loader {
 public:
  Loader(std::function<Batch(std::int64_t)> make, std::int64_t first, std::int64_t last);
  ~Loader();
  Batch next();  // the next batch in order; rethrows the producer's error as saga::Error

 private:
  void run(std::int64_t first, std::int64_t last);

  std::function<Batch(std::int64_t)> make_;  // batch of a step
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Batch> queue_;  // made, not yet taken (at most 4)
  std::string error_;        // the producer's error, if any
  bool stop_ = false;        // the consumer is gone
  std::thread thread_;
};

// Loss terms summed over samples, and the ranking measure; one row of log.csv.
struct Averages {
  double loss = 0, traj = 0, score = 0, smooth = 0, safe = 0, goal = 0, acc = 0;
  std::int64_t n = 0;
  RankingCounts ranking;
  // With `clearance` (candidate_clearance), the safe- and collision-choice counts too.
  void add(const LossTerms& l, const torch::Tensor& predicted, int count, const torch::Tensor& clearance = {});
  std::string csv() const;  // samples and the means, as kCsvHeader's columns
  double mean(double sum) const { return n > 0 ? sum / n : 0.0; }
};

// top1, top3, regret, safe_choice, collision_choice: the offline measure of the score head
// (RankingCounts) over the rows' samples; the last two are empty where clearance was not checked
// (the train rows).
extern const char* const kCsvHeader;

// The samples a run uses: the first max_samples of the dataset (all when 0).
std::int64_t usable_samples(const Dataset& ds, const TrainConfig& tc);

// LibTorch's intra-op threads for train.threads (0 = all cores but one, the loader's); returns the count.
int use_threads(const TrainConfig& tc);

// The samples a run holds out for validation: the first val_fraction of a seeded permutation.
struct Split {
  std::vector<std::int64_t> val, train;
};
Split split_samples(std::int64_t N, const TrainConfig& tc);

// The losses and the measure of `net` (eval mode, no gradient) over `batches` batches made by
// `make`, the clearance of every candidate checked on the batch's ESDFs.
Averages evaluate_batches(model::PlannerNet& net, std::int64_t batches, const std::function<Batch(std::int64_t)>& make,
                          const model::ModelConfig& mc, const CostWeights& w);

// The validation losses and the ranking measure of `net` over `samples` (eval mode, no gradient;
// the augmentation seeded apart from training's, the same for every epoch and model).
Averages evaluate_on(model::PlannerNet& net, const Dataset& ds, const std::vector<std::int64_t>& samples,
                     const std::shared_ptr<const EsdfBank>& bank, const model::ModelConfig& mc, const TrainConfig& tc,
                     const CostWeights& w, const AugmentConfig& aug);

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

// What the weights are trained for besides the network: the cost, the state augmentation and the
// optimisation settings that change the result (not threads or log cadence, nor the epoch count
// unless the learning-rate schedule depends on it). The manifest records it; a checkpoint
// carries it, so a resume cannot switch objective half way.
// `data`: TrainingData::objective_yaml(), appended under data: when not empty.
// `loop`: closed-loop training's settings, under closed_loop: when it is on.
std::string objective_yaml(const CostWeights& w, const AugmentConfig& g, const TrainConfig& t,
                           const std::string& data = "", const ClosedLoopConfig& loop = {});

// The weights of model file `path` into `net`, whose architecture it must have (all but the
// initialisation seed, which the copied weights make moot).
void init_weights(model::PlannerNet& net, const std::string& path);

// Where a run stands, as a checkpoint stores it.
struct RunPosition {
  int epoch = 0;                  // the epoch to continue
  std::int64_t step_in_epoch = 0;  // the step in it
  std::int64_t global_step = 0;    // steps trained
  double elapsed_s = 0.0;          // training time so far
};

// Written atomically (a temporary file renamed). `log`: the run's log.csv so far, kept inside
// (a parked run's one file, saga train --park); "" = none.
void save_checkpoint(model::PlannerNet& net, torch::optim::AdamW& opt, const RunPosition& at,
                     const std::string& objective, const std::string& path, const std::string& log = "");
// The log.csv a checkpoint keeps inside ("" when it keeps none); throws saga::Error naming the
// file when it cannot be read.
std::string checkpoint_log(const std::string& path);
// Loads a checkpoint into `net` and `opt`; throws saga::Error when it is unreadable or was made
// with another model configuration or `objective`.
RunPosition load_checkpoint(model::PlannerNet& net, torch::optim::AdamW& opt, const std::string& objective,
                            const std::string& path);

// Data-parallel runs (saga/train/distributed.hpp): `a`'s sums over every rank, in place; a digest
// of every parameter's and buffer's bytes (ranks compare it); the float buffers (the batch-norm
// running statistics) replaced by their mean over the ranks.
void sum_over_ranks(Averages& a, Collective& col);
std::string weights_digest(const model::PlannerNet& net);
void average_buffers_over_ranks(model::PlannerNet& net, Collective& col);

}  // namespace saga::train::detail
