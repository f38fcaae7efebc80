#pragma once
// Training through the differentiable trajectory cost: AdamW, a 10% validation split, gradient
// clipping, a CSV log of every loss term, atomic checkpoints and --resume after an interruption
// (kill -9 loses at most the interval since the last checkpoint).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/model/model_config.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/closed_loop.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/distributed.hpp"
#include "saga/train/map_bank.hpp"
#include "saga/world/camera.hpp"

namespace saga::train {

struct TrainConfig {
  int epochs = 10;
  int batch_size = 16;
  double learning_rate = 1.5e-4;
  // "constant" (the reference's) or "cosine": from learning_rate at the first step down to 0 at
  // the last of the `epochs`, so a cosine run cannot be lengthened by --resume.
  std::string lr_schedule = "constant";
  double weight_decay = 1e-2;
  double grad_clip_norm = 5.0;
  double val_fraction = 0.1;
  std::uint64_t seed = 0;
  int threads = 0;                // LibTorch's threads; 0 = every core (the loader beside them, at a lower priority)
  int checkpoint_every_steps = 500;
  int log_every_steps = 50;
  std::int64_t max_samples = 0;   // use only the first N samples of the dataset (0 = all)
  // A model file whose weights the run starts from instead of the seeded initialisation
  // (fine-tuning; its architecture must be the run's); "" = none.
  std::string init_from;
  // The training step's fused loops: the cost's ESDF lookup with its gradient (EsdfBank's fused
  // sample) and the clipping with AdamW (saga/train/optimizer.hpp), rather than LibTorch's
  // operations: the same step within float rounding, not bit for bit (the first shipped models were
  // trained with false, which reproduces them).
  bool fused = true;
  // Each batch norm of the backbone and the ReLU after it as one function, forward and backward
  // (saga/model/batch_norm.hpp's forward_relu): the same step within float rounding; false:
  // LibTorch's batch_norm and relu, as every run before it (the 50-epoch models of the map bank).
  bool fused_norm = true;
  // The backbone on oneDNN's blocked layout through forward and backward (BackboneImpl::
  // set_blocked_layout; fp32 only, refused with bf16): measured level with fused_norm on this
  // project's 2-core machine (docs/performance.md), so off by default.
  bool blocked_layout = false;
  // Also write each epoch's weights as RUN/epoch-NNN.pt (a model file, after that epoch's
  // validation): to fly every checkpoint of a run (the noise floor of flight success).
  bool keep_epoch_models = false;
  // A data-parallel run (--world-size, --nproc): batch-norm statistics over every rank's batch
  // (the weights of one process with the whole batch, within rounding), or each rank's own
  // (PyTorch's DistributedDataParallel without SyncBatchNorm: fewer synchronisations a step,
  // statistics of B / N samples). No effect in one process.
  bool sync_batch_norm = true;
  // The step's arithmetic: "fp32", or "bf16" (forward and backward on a bfloat16 copy of the
  // network, the weights the optimiser updates and its state in fp32; only on CPUs with
  // AVX512_BF16 or AMX, refused elsewhere: saga/train/precision.hpp). Validation is fp32.
  std::string precision = "fp32";
  // Batches read each map's depth from its depth store (depth/NAME.u16 beside the samples, made
  // once: 2 bytes a pixel, 13.8 GB for the map bank) rather than decoding PNGs at every step:
  // the same floats, no decoding on the loader's core (saga/train/dataset.hpp's DepthSource).
  bool depth_store = true;
};

TrainConfig read_train_config(const Config& config);

// The learning rate of step `step` (0-based) of `steps_total` under config.lr_schedule.
double learning_rate_at(const TrainConfig& config, std::int64_t step, std::int64_t steps_total);

struct TrainProgress {
  int epoch = 0, epochs = 0;
  std::int64_t step = 0, steps_total = 0;
  double samples_per_s = 0.0, eta_s = 0.0, loss = 0.0;
};

struct TrainSummary {
  // Stopped by the job's budget at a checkpoint before the last epoch's end: no model file yet;
  // the run folder resumes (TrainJob::resume, saga train --resume).
  bool stopped = false;
  std::int64_t steps_total = 0;  // of the whole run
  std::int64_t steps = 0;
  double seconds = 0.0;             // wall time of this run (not counting earlier interrupted runs)
  double samples_per_s = 0.0;
  double final_train_loss = 0.0, final_val_loss = 0.0;
  double final_val_safety = 0.0, final_val_goal = 0.0, final_val_smoothness = 0.0, final_val_acc = 0.0,
         final_val_score = 0.0;
  RankingCounts final_val_ranking;  // the offline measure of the score head on the validation split
  std::string model_path;
  // A data-parallel run (saga/train/distributed.hpp): its ranks, the seconds a step waited for the
  // gradients' all-reduce after its backward pass (the part the backward pass did not hide), and
  // the bytes each rank all-reduced a step in how many buckets.
  int world_size = 1;
  double comm_wait_s_per_step = 0.0;
  std::int64_t allreduce_bytes_per_step = 0;
  int buckets = 0;
  // Where this run's steps spent their wall time, in milliseconds a step: waiting for the loader's
  // batch, the network's forward, the cost, the backward pass (with the bf16 copy's hand-back and
  // a data-parallel run's all-reduce), the optimiser, and the rest (logging, checkpoints, the
  // epochs' validation); and the CPU time the loader's thread spent making a batch.
  struct StepProfile {
    double wait_ms = 0, forward_ms = 0, cost_ms = 0, backward_ms = 0, optimiser_ms = 0, other_ms = 0;
    double loader_cpu_ms = 0;  // the loader's CPU time a batch, on its own thread beside the step
  } step_profile;
};

// What a training run trains, on what, and where it writes.
struct TrainJob {
  model::ModelConfig model;  // the network (its seed is train.seed's)
  TrainConfig train;         // the optimisation
  CostWeights weights;       // the objective
  AugmentConfig augment;     // the motion states drawn per sample
  std::string data_dir;      // saga dataset's folder; "" = the map bank (below)
  std::string run_dir;       // log.csv, checkpoint.pt, model.pt and manifest.yaml
  bool resume = false;       // continue from run_dir's checkpoint
  std::string command_line;  // what the manifest records as the command that made the model
  BankConfig bank;              // the map bank (saga/train/map_bank.hpp), when data_dir is ""
  DatasetConfig bank_geometry;  // its maps' geometry (bank_geometry())
  world::CameraConfig camera;   // its depth camera
  // Closed-loop training (saga/train/closed_loop.hpp; off unless closed_loop.share > 0): each
  // round's flights by `collect` (saga/train/closed_loop_flights.hpp), their states kept in
  // run_dir/closed-loop/epoch-NNN.states (a resumed run reads them rather than flying again) and
  // each round's own flight outcomes in run_dir/closed-loop/rounds.csv.
  ClosedLoopConfig closed_loop;
  ClosedLoopCollector collect;
  // A data-parallel run's membership (saga/train/distributed.hpp; nullptr = one process): this
  // rank trains its share of every batch, rank 0 alone writes the run folder (which every rank
  // reads: a folder all ranks share), and the weights are the same on every rank after each step.
  Collective* collective = nullptr;
  // This invocation's budget (0 = none): stop at a checkpoint after `max_steps` steps, or before
  // `max_minutes` of wall time (the next step, an epoch's validation and the checkpoint's write
  // predicted from this run's own timings), so that `resume` continues it exactly: the weights
  // at the end are those of a run in one go. Not in a data-parallel run (the ranks' clocks would
  // disagree where to stop); max_steps is.
  double max_minutes = 0.0;
  std::int64_t max_steps = 0;
  // A parked run (saga train --park FILE; docs/training.md): every checkpoint is also written to
  // this one file, with the log inside, at most kMaxParkBytes (a file a repository can hold, so a
  // run outlives its machine); `resume` starts from it when run_dir has no checkpoint (a fresh
  // clone), and it is deleted when the run ends. One process only (not data-parallel), and not
  // with closed-loop rounds (their states are files of the run folder). "" = none.
  std::string park_path;
};
inline constexpr std::int64_t kMaxParkBytes = 8'000'000;

// Trains job.model on job.data_dir or the map bank, writing into job.run_dir: log.csv, checkpoint.pt, model.pt
// and manifest.yaml (src/train/trainer.cpp's Trainer: resume, epochs, evaluation, manifest).
TrainSummary train(const TrainJob& job, const std::function<void(const TrainProgress&)>& progress = {});

// The offline measure of a model file: the ranking of its candidates by predicted score against
// their true J and their clearance (RankingCounts), the losses beside it. On a dataset: over the
// validation split that train() holds out for config's seed and val_fraction (the samples a run
// trained on that dataset never saw), or over every sample. Without a dataset: over the map bank's
// validation maps, which no training map of the bank shares a seed with. The augmentation is the
// validation's.
struct ScoreReport {
  std::int64_t samples = 0;
  double loss = 0.0, score_loss = 0.0, mean_cost = 0.0;
  RankingCounts ranking;
};
struct ScoreJob {
  std::string data_dir;      // "" = the map bank's validation maps
  bool all_samples = false;  // a dataset's every sample, not its validation split
  TrainConfig train;
  CostWeights weights;
  AugmentConfig augment;
  BankConfig bank;
  DatasetConfig bank_geometry;
  world::CameraConfig camera;
};
// Scores each model on the same held-out samples (the bank's maps built once); `each` is called
// as each model is done.
void score_models(const std::vector<std::string>& model_paths, const ScoreJob& job,
                  const std::function<void(const std::string& path, const ScoreReport&)>& each);
ScoreReport score_model(const std::string& model_path, const std::string& data_dir, const TrainConfig& config,
                        const CostWeights& weights, const AugmentConfig& augment, bool all_samples = false);

}  // namespace saga::train
