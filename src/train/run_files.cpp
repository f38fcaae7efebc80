// The files a training run writes: checkpoints (the run folder's and the park file), and at its
// end the model file with its provenance and the run's manifest.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/model/model_file.hpp"
#include "training_run.hpp"

namespace saga::train::detail {

namespace fs = std::filesystem;

void Trainer::checkpoint(const RunPosition& at) {
  if (!writer()) return;
  const auto t = std::chrono::steady_clock::now();
  save_checkpoint(net_, *opt_, at, objective_, ckpt_);
  if (!job_.park_path.empty()) {
    const fs::path park(job_.park_path);
    if (park.has_parent_path()) fs::create_directories(park.parent_path());
    // Written beside it and checked before it replaces the last park file, which an oversized one
    // leaves as it was.
    const std::string next = job_.park_path + ".next";
    save_checkpoint(net_, *opt_, at, objective_, next, read_file(log_path_, "the run's log"));
    const auto bytes = static_cast<std::int64_t>(fs::file_size(next));
    if (bytes > kMaxParkBytes) {
      fs::remove(next);
      throw error("the park file '", job_.park_path, "' would be ", bytes / 1e6, " MB, more than the ", kMaxParkBytes / 1e6,
                  " MB a run in progress may keep in a repository (a smaller backbone, or train without --park); "
                  "the run folder's checkpoint is written and resumes, the park file is the one before");
    }
    fs::rename(next, park);
  }
  checkpoint_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

TrainSummary Trainer::summary(const Averages& val) const {
  TrainSummary s;
  s.steps = at_.global_step;
  s.steps_total = steps_per_epoch_ * tc_.epochs;
  s.seconds = elapsed();
  s.samples_per_s = (at_.global_step - first_global_) * tc_.batch_size / std::max(s.seconds, 1e-9);
  s.final_train_loss = final_train_loss_;
  s.final_val_loss = val.mean(val.loss);
  s.final_val_safety = val.mean(val.safe);
  s.final_val_goal = val.mean(val.goal);
  s.final_val_smoothness = val.mean(val.smooth);
  s.final_val_acc = val.mean(val.acc);
  s.final_val_score = val.mean(val.score);
  s.final_val_ranking = val.ranking;
  const double per_step = 1e3 / static_cast<double>(std::max<std::int64_t>(1, at_.global_step - first_global_));
  auto& p = s.step_profile;
  p.wait_ms = spent_.wait * per_step;
  p.forward_ms = spent_.forward * per_step;
  p.cost_ms = spent_.cost * per_step;
  p.backward_ms = spent_.backward * per_step;
  p.optimiser_ms = spent_.optimiser * per_step;
  p.loader_cpu_ms = spent_.loader_cpu * per_step;
  p.other_ms = std::max(0.0, s.seconds * per_step - p.wait_ms - p.forward_ms - p.cost_ms - p.backward_ms - p.optimiser_ms);
  if (col_) {
    s.world_size = col_->world_size();
    s.comm_wait_s_per_step = comm_wait_s_ / std::max<std::int64_t>(1, at_.global_step - first_global_);
    s.allreduce_bytes_per_step = col_->gradient_bytes();
    s.buckets = col_->buckets();
  }
  return s;
}

std::string Trainer::meta_yaml(const TrainSummary& summary, const Averages& val, int epochs) const {
  YAML::Emitter meta;
  meta << YAML::BeginMap;
  meta << YAML::Key << "command" << YAML::Value << job_.command_line;
  data_->describe(meta);
  meta << YAML::Key << "seed" << YAML::Value << tc_.seed;
  meta << YAML::Key << "epochs" << YAML::Value << epochs;
  meta << YAML::Key << "batch_size" << YAML::Value << tc_.batch_size;
  meta << YAML::Key << "learning_rate" << YAML::Value << tc_.learning_rate;
  meta << YAML::Key << "lr_schedule" << YAML::Value << tc_.lr_schedule;
  meta << YAML::Key << "steps" << YAML::Value << at_.global_step;
  meta << YAML::Key << "training_seconds" << YAML::Value << summary.seconds + at_.elapsed_s;
  meta << YAML::Key << "threads" << YAML::Value << threads_;
  meta << YAML::Key << "precision" << YAML::Value << tc_.precision;
  if (col_) meta << YAML::Key << "world_size" << YAML::Value << col_->world_size();
  if (col_) meta << YAML::Key << "sync_batch_norm" << YAML::Value << tc_.sync_batch_norm;
  meta << YAML::Key << "final_train_loss" << YAML::Value << summary.final_train_loss;
  meta << YAML::Key << "final_val" << YAML::Value << YAML::BeginMap;
  meta << YAML::Key << "loss" << YAML::Value << summary.final_val_loss;
  meta << YAML::Key << "score" << YAML::Value << summary.final_val_score;
  meta << YAML::Key << "smoothness" << YAML::Value << summary.final_val_smoothness;
  meta << YAML::Key << "safety" << YAML::Value << summary.final_val_safety;
  meta << YAML::Key << "goal" << YAML::Value << summary.final_val_goal;
  meta << YAML::Key << "acceleration" << YAML::Value << summary.final_val_acc;
  meta << YAML::Key << "top1" << YAML::Value << val.ranking.top1_rate();
  meta << YAML::Key << "top3" << YAML::Value << val.ranking.top3_rate();
  meta << YAML::Key << "regret" << YAML::Value << val.ranking.mean_regret();
  meta << YAML::Key << "safe_choice" << YAML::Value << val.ranking.safe_choice_rate();
  meta << YAML::Key << "collision_choice" << YAML::Value << val.ranking.collision_choice_rate();
  meta << YAML::Key << "lowest_j_unsafe" << YAML::Value << val.ranking.best_j_unsafe_rate();
  meta << YAML::Key << "samples" << YAML::Value << val.n;
  meta << YAML::EndMap;
  meta << YAML::Key << "objective" << YAML::Value << YAML::Load(objective_);
  meta << YAML::EndMap;
  return std::string(meta.c_str()) + "\n";
}

void Trainer::write_model(TrainSummary& summary, const Averages& val) {
  const std::string meta = meta_yaml(summary, val, tc_.epochs);
  summary.model_path = job_.run_dir + "/model.pt";
  net_->eval();
  model::save_model(net_, summary.model_path, meta);
  write_file_atomically(job_.run_dir + "/manifest.yaml", net_->config().to_yaml() + "\n" + meta);
}

}  // namespace saga::train::detail
