#pragma once
// One training run of saga::train::train (saga/train/trainer.hpp): its state and steps. The run's
// epochs live in trainer.cpp, the files it writes (checkpoints, the park file, the model file
// and its manifest) in run_files.cpp. Internal to saga::train.
#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "saga/model/networks.hpp"
#include "saga/train/distributed.hpp"
#include "saga/train/precision.hpp"
#include "saga/train/trainer.hpp"
#include "checkpoint.hpp"
#include "evaluation.hpp"
#include "rank_sums.hpp"
#include "training_data.hpp"

namespace saga::train::detail {

// One training run: set up (or resumed) in the constructor, then its epochs, each followed by the
// validation and a checkpoint, then the model file and its manifest.
class Trainer {
 public:
  explicit Trainer(const TrainJob& job);
  TrainSummary run(const std::function<void(const TrainProgress&)>& progress);

 private:
  void resume();  // the checkpoint's weights, optimiser and position; the log up to it
  void start();   // a fresh run: no checkpoint there, optional init_from, a new log
  void run_epoch(int epoch, std::int64_t first_step, std::ofstream& log,
                 const std::function<void(const TrainProgress&)>& progress);
  Averages evaluate();  // the validation split (each rank its share, summed over the ranks)
  bool writer() const { return col_ == nullptr || col_->rank() == 0; }  // writes the run folder
  void reduce(Averages& a) {  // sums over the ranks (nothing in one process)
    if (col_) sum_over_ranks(a, *col_);
  }
  // Ranks with their own batch-norm statistics (train.sync_batch_norm = false): the running
  // statistics averaged over the ranks, at every checkpoint and epoch end (so that the files, the
  // validation and a resumed run see one set, the same on every rank).
  void equalize_buffers() {
    if (col_ && !tc_.sync_batch_norm) average_buffers_over_ranks(net_, *col_);
  }
 public:
  // Throws on every rank unless all were started with the same network, objective and run.
  void require_same_configuration() {
    col_->require_same("configuration", net_->config().to_yaml() + "\n" + objective_ + "\nepochs: " +
                                            std::to_string(tc_.epochs) + "\nresume: " + (job_.resume ? "true" : "false") +
                                            "\ndata: " + job_.data_dir + "\nrun: " + job_.run_dir +
                                            "\nstart: step " + std::to_string(at_.global_step) +
                                            "\nmax_steps: " + std::to_string(job_.max_steps) +
                                            "\nsync_batch_norm: " + (tc_.sync_batch_norm ? "true" : "false"));
  }

 private:
  double elapsed() const;  // this run's wall time so far
  // Closed-loop training: round `epoch`'s states from its file, or flown now (`fly`) and saved.
  void closed_loop_round(int epoch, bool fly);
  TrainSummary summary(const Averages& val) const;
  void write_model(TrainSummary& summary, const Averages& val);  // model.pt and manifest.yaml
  std::string meta_yaml(const TrainSummary& summary, const Averages& val, int epochs) const;  // the model file's provenance

  TrainJob job_;                   // as asked
  const TrainConfig& tc_;          // job_.train
  Collective* col_;                // job_.collective
  Share share_;                    // this rank's part of every batch
  Precision precision_;            // tc_.precision, checked against the CPU before the data is opened
  std::unique_ptr<TrainingData> data_;  // the samples: a dataset or the map bank
  model::ModelConfig mc_;          // job_.model with the data's depth range and the run's seed
  std::int64_t steps_per_epoch_;   // whole batches of an epoch's training samples
  int threads_;                    // LibTorch's intra-op threads
  std::string objective_;          // objective_yaml: what a checkpoint must match
  std::string ckpt_, log_path_;    // in the run folder
  model::PlannerNet net_;          // being trained
  std::unique_ptr<torch::optim::AdamW> opt_;
  std::unique_ptr<Bf16Step> low_;  // train.precision: bf16's copy of net_
  RunPosition at_;                 // where the run continues from
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::int64_t first_global_ = 0;  // the global step this run started at
  double final_train_loss_ = 0.0;  // of the last train row
  Averages window_;                // the train rows' running sums
  double comm_wait_s_ = 0.0;       // waited for the gradients' all-reduce, this run
  struct StepSeconds {
    double wait = 0, forward = 0, cost = 0, backward = 0, optimiser = 0, loader_cpu = 0;
  } spent_;  // this run's seconds in each part of its steps (summary() makes them ms a step)
  // The job's budget: whether to stop before step `s` of `epoch` (one of steps_per_epoch_), from
  // this run's timings; the seconds the last validation and checkpoint took (-1: none yet).
  bool out_of_budget(std::int64_t s) const;
  // The checkpoint at `at`, into the run folder and the park file (writer only).
  void checkpoint(const RunPosition& at);
  bool stopped_ = false;
  double validation_s_ = -1.0, checkpoint_s_ = -1.0;
};

}  // namespace saga::train::detail
