#pragma once
// What a run's weights are trained for (the objective a checkpoint carries), initial weights from a
// model file, and the checkpoint a run resumes from. Internal to saga::train.
#include <torch/torch.h>

#include <cstdint>
#include <string>

#include "saga/model/networks.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/closed_loop.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/trainer.hpp"

namespace saga::train::detail {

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

}  // namespace saga::train::detail
