#pragma once
// A map bank small enough for a unit test: 20 x 20 m maps whose ESDFs take milliseconds, 6
// training maps of 10 poses, 2 validation maps, 6 steps of 8 an epoch in 2 groups.
#include <string>

#include "saga/train/dataset.hpp"
#include "saga/train/map_bank.hpp"
#include "saga/train/trainer.hpp"
#include "support/temp_dir.hpp"

namespace saga::testing {

inline train::DatasetConfig small_maps() {
  train::DatasetConfig d;
  d.map_size_x_m = 20;
  d.map_size_y_m = 20;
  d.pose_margin_m = 3;
  d.z_max_m = 4;
  d.esdf_above_m = 1;
  return d;
}

// In this process's scratch folder `dir_name`, which this call clears: call it once per process
// (a static) and copy the result.
inline train::BankConfig tiny_bank(const std::string& dir_name) {
  train::BankConfig b;
  b.dir = temp_dir(dir_name, false);
  b.samples_per_map = 10;
  b.train_maps = 6;
  b.val_maps = 2;
  b.maps_per_epoch = 4;
  b.maps_resident = 2;
  b.samples_per_epoch = 48;  // 6 steps of 8: 2 groups of 3 steps
  b.val_samples_per_map = 6;
  return b;
}

// A SAGA run of `epochs` epochs from `bank` into `run`: batches of 8, one thread (bit for bit
// reproducible), a checkpoint and a log row every 2 steps, seed 4.
inline train::TrainJob tiny_bank_job(const train::BankConfig& bank, const std::string& run, int epochs) {
  train::TrainJob job;
  job.train.epochs = epochs;
  job.train.batch_size = 8;
  job.train.threads = 1;
  job.train.checkpoint_every_steps = 2;
  job.train.log_every_steps = 2;
  job.train.seed = 4;
  job.bank = bank;
  job.bank_geometry = small_maps();
  job.run_dir = run;
  job.command_line = "test";
  return job;
}

}  // namespace saga::testing
