#pragma once
// The losses and the offline measure of a network over batches (a run's log rows, the held-out
// validation, saga score), and the validation split. Internal to saga::train.
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "saga/model/networks.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/trainer.hpp"
#include "batch.hpp"

namespace saga::train::detail {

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

}  // namespace saga::train::detail
