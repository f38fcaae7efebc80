#pragma once
// The parts of a training run (saga/train/trainer.hpp) that score_model shares: batches and their
// background loader, the loss averages and log rows, the validation split and its evaluation, the
// objective text and the checkpoint. Internal to saga::train.
#include <torch/torch.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "saga/model/networks.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/trainer.hpp"

namespace saga::train::detail {

// One batch: the network's inputs and the cost's.
struct Batch {
  torch::Tensor depth, obs;
  CostInputs in;
};

// Samples order[first, first + count) with their motion states drawn from `aug_seed`.
Batch make_batch(const Dataset& ds, const std::vector<std::int64_t>& order, std::int64_t first, int count,
                 std::uint64_t aug_seed, const model::ModelConfig& mc, const AugmentConfig& aug);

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
  void add(const LossTerms& l, const torch::Tensor& predicted, int count);
  std::string csv() const;  // samples and the means, as kCsvHeader's columns
  double mean(double sum) const { return n > 0 ? sum / n : 0.0; }
};

// top1, top3, regret: the offline measure of the score head (RankingCounts) over the rows' samples.
extern const char* const kCsvHeader;

// The samples a run uses: the first max_samples of the dataset (all when 0).
std::int64_t usable_samples(const Dataset& ds, const TrainConfig& tc);

// LibTorch's intra-op threads for train.threads (0 = all cores); returns the count.
int use_threads(const TrainConfig& tc);

// The samples a run holds out for validation: the first val_fraction of a seeded permutation.
struct Split {
  std::vector<std::int64_t> val, train;
};
Split split_samples(std::int64_t N, const TrainConfig& tc);

// The validation losses and the ranking measure of `net` over `samples` (eval mode, no gradient;
// the augmentation seeded apart from training's, the same for every epoch and model).
Averages evaluate_on(model::PlannerNet& net, const Dataset& ds, const std::vector<std::int64_t>& samples,
                     const EsdfBank& bank, const model::ModelConfig& mc, const TrainConfig& tc, const CostWeights& w,
                     const AugmentConfig& aug);

// What the weights are trained for besides the network: the cost, the state augmentation and the
// optimisation settings that change the result (not threads or log cadence, nor the epoch count
// unless the learning-rate schedule depends on it). The manifest records it; a checkpoint
// carries it, so a resume cannot switch objective half way.
std::string objective_yaml(const CostWeights& w, const AugmentConfig& g, const TrainConfig& t);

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

void save_checkpoint(model::PlannerNet& net, torch::optim::AdamW& opt, const RunPosition& at,
                     const std::string& objective, const std::string& path);
// Loads a checkpoint into `net` and `opt`; throws saga::Error when it is unreadable or was made
// with another model configuration or `objective`.
RunPosition load_checkpoint(model::PlannerNet& net, torch::optim::AdamW& opt, const std::string& objective,
                            const std::string& path);

}  // namespace saga::train::detail
