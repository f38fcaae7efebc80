#include "saga/train/trainer.hpp"

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "saga/core/allocator.hpp"
#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/core/frames.hpp"
#include "saga/model/batch_norm.hpp"
#include "saga/model/convert.hpp"
#include "saga/model/model_file.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/optimizer.hpp"
#include "saga/train/precision.hpp"
#include "training_parts.hpp"

namespace saga::train {

namespace fs = std::filesystem;

namespace {

using namespace detail;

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
  // The job's budget: whether to stop before step `s` of `epoch` (one of steps_per_epoch_), from
  // this run's timings; the seconds the last validation and checkpoint took (-1: none yet).
  bool out_of_budget(std::int64_t s) const;
  // The checkpoint at `at`, into the run folder and the park file (writer only).
  void checkpoint(const RunPosition& at);
  bool stopped_ = false;
  double validation_s_ = -1.0, checkpoint_s_ = -1.0;
};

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

bool Trainer::out_of_budget(std::int64_t s) const {
  const std::int64_t done = at_.global_step - first_global_;
  if (job_.max_steps > 0 && done >= job_.max_steps) return true;
  if (!(job_.max_minutes > 0)) return false;
  // (A budget that fits no step at all is refused in run_epoch, not stopped at: it would stop there again.)
  const double el = elapsed();
  // The next step as long as the slowest likely one (twice the mean; the first step's own time
  // unknown, one second), the validation when the step ends the epoch (measured, or a step's time
  // for every batch of the validation split), and the checkpoint's write (measured, or 2 s).
  const double step_s = done > 0 ? 2.0 * el / static_cast<double>(done) : 1.0;
  double need = step_s + (checkpoint_s_ >= 0 ? 2.0 * checkpoint_s_ : 2.0);
  if (s + 1 == steps_per_epoch_)
    need += validation_s_ >= 0 ? 1.5 * validation_s_ : step_s * std::max(1.0, tc_.val_fraction * steps_per_epoch_);
  return el + need >= 60.0 * job_.max_minutes;
}

std::unique_ptr<TrainingData> open_data(const TrainJob& job) {
  if (job.closed_loop.enabled() && !job.data_dir.empty())
    throw error(kClosedLoopNeedsTheBank);
  if (!job.data_dir.empty()) return open_dataset_data(job.data_dir, job.train);
  return open_bank_data(job.bank, job.bank_geometry, job.camera, job.train, /*training=*/true);
}

model::ModelConfig run_model(const TrainJob& job, const TrainingData& ds) {
  model::ModelConfig mc = job.model;
  if (ds.width() != mc.input_width || ds.height() != mc.input_height)
    throw error(job.data_dir.empty() ? std::string("the map bank's camera") : "dataset '" + job.data_dir + "'",
                " gives ", ds.width(), "x", ds.height(), " depth images, the model expects ", mc.input_width, "x",
                mc.input_height);
  mc.max_depth_m = ds.max_range_m();
  mc.seed = job.train.seed;
  return mc;
}

Trainer::Trainer(const TrainJob& job)
    : job_(job),
      tc_(job_.train),
      col_(job_.collective),
      share_(col_ ? Share{col_->rank(), col_->world_size()} : Share{}),
      precision_([&] {
        const Precision p = parse_precision(tc_.precision);
        require_precision(p, cpu_bf16_instructions());
        return p;
      }()),
      data_(open_data(job_)),
      mc_(run_model(job_, *data_)),
      steps_per_epoch_(data_->train_samples() / tc_.batch_size),
      threads_(use_threads(tc_)),
      objective_(objective_yaml(job_.weights, job_.augment, tc_, data_->objective_yaml(), job_.closed_loop)),
      ckpt_(job_.run_dir + "/checkpoint.pt"),
      log_path_(job_.run_dir + "/log.csv"),
      net_(model::make_network(mc_)) {
  if (job_.closed_loop.enabled() && !job_.collect)
    throw error("closed_loop.share is ", job_.closed_loop.share, " but this trainer was given no flights to collect");
  if (!(job_.max_minutes >= 0 && job_.max_minutes <= 1e7))
    throw error("--max-minutes must be in [0, 1e7] (0: no limit), got ", job_.max_minutes);
  if (job_.max_steps < 0) throw error("--max-steps must be >= 0 (0: no limit), got ", job_.max_steps);
  if (col_ && precision_ == Precision::kBf16)
    throw error("train.precision: bf16 is for a run of one process (a data-parallel run all-reduces fp32 gradients); "
                "use train.precision: fp32 with --world-size / --nproc");
  if (!job_.park_path.empty() && (col_ || job_.closed_loop.enabled()))
    throw error("--park keeps one process's run without closed-loop rounds (", col_ ? "this run is data-parallel" : "closed_loop.share > 0",
                "): its checkpoint alone must resume it");
  if (col_ && job_.max_minutes > 0)
    throw error("--max-minutes is not for a data-parallel run (its ranks' clocks would disagree where to stop); "
                "give --max-steps, which every rank counts alike");
  if (steps_per_epoch_ < 1)
    throw error(job_.data_dir.empty() ? std::string("the map bank") : "dataset '" + job_.data_dir + "'", " has ",
                data_->train_samples(), " training samples an epoch, fewer than one batch of ", tc_.batch_size);
  if (col_ && tc_.batch_size % col_->world_size() != 0)
    throw error("train.batch_size (", tc_.batch_size, ") must be a multiple of --world-size (", col_->world_size(),
                "): every rank trains an equal share of every batch");
  // A run that cannot start (a bad --init model, a foreign checkpoint) leaves no half-made
  // folder behind: the folder is removed again when this constructor made it.
  const bool existed = fs::exists(job_.run_dir);
  if (writer()) fs::create_directories(job_.run_dir);
  try {
    opt_ = std::make_unique<torch::optim::AdamW>(
        net_->parameters(), torch::optim::AdamWOptions(tc_.learning_rate).weight_decay(tc_.weight_decay));
    const bool parked = !job_.park_path.empty() && fs::exists(job_.park_path);
    if (parked && !job_.resume)
      throw error("the park file '", job_.park_path, "' holds a run in progress: pass --resume to continue it");
    if (!job_.park_path.empty() && job_.resume && !parked && !fs::exists(ckpt_))
      throw error("--resume --park: neither '", ckpt_, "' nor the park file '", job_.park_path,
                  "' exists (a run that ended deletes its park file): nothing to continue; leave out --resume to start one");
    bool from_park = false;
    if (job_.resume && !fs::exists(ckpt_) && parked) {
      // A fresh clone: the run folder from the park file (copied, then renamed into place), the log
      // from inside it.
      const std::string log = checkpoint_log(job_.park_path);
      fs::copy_file(job_.park_path, ckpt_ + ".tmp", fs::copy_options::overwrite_existing);
      fs::rename(ckpt_ + ".tmp", ckpt_);
      if (!log.empty()) write_file_atomically(log_path_, log);
      from_park = true;
    }
    if (job_.resume && fs::exists(ckpt_)) {
      try {
        resume();
      } catch (const Error& e) {
        if (!from_park) throw;
        std::error_code ec;
        fs::remove(ckpt_, ec);  // the copies go again: the park file alone stays what it was
        fs::remove(log_path_, ec);
        throw error("park file '", job_.park_path, "': ", e.what());
      }
    } else {
      start();
    }
  } catch (...) {
    std::error_code ec;
    if (!existed && writer()) fs::remove_all(job_.run_dir, ec);
    throw;
  }
  if (col_) col_->watch_gradients(net_->parameters());
  net_->set_legacy_tokens(!tc_.fused);  // train.fused = false: every float rounding as before
  if (precision_ == Precision::kBf16) low_ = std::make_unique<Bf16Step>(net_, mc_, !tc_.fused);
  first_global_ = at_.global_step;
}

void Trainer::resume() {
  at_ = load_checkpoint(net_, *opt_, objective_, ckpt_);
  if (!writer()) return;
  // Keep the log rows up to the checkpoint: what came after it is trained again.
  std::istringstream in(fs::exists(log_path_) ? read_file(log_path_, "training log") : std::string());
  std::ostringstream kept;
  kept << kCsvHeader << "\n";
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string e, s;
    std::getline(ls, e, ',');
    std::getline(ls, s, ',');
    char* end = nullptr;
    const long long step = std::strtoll(s.c_str(), &end, 10);
    if (!s.empty() && *end == '\0' && step <= at_.global_step) kept << line << "\n";
  }
  write_file_atomically(log_path_, kept.str());
}

void Trainer::start() {
  if (fs::exists(ckpt_) && !job_.resume)
    throw error("run folder '", job_.run_dir, "' already holds a checkpoint: pass --resume to continue it, or use a new --out");
  if (!tc_.init_from.empty()) init_weights(net_, tc_.init_from);
  if (writer()) write_file_atomically(log_path_, std::string(kCsvHeader) + "\n");
}

double Trainer::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void Trainer::run_epoch(int epoch, std::int64_t first, std::ofstream& log,
                        const std::function<void(const TrainProgress&)>& progress) {
  Loader loader([&](std::int64_t s) { return data_->batch(epoch, s, mc_, tc_, job_.augment, share_); }, first,
                steps_per_epoch_);
  const int count = share_.size(tc_.batch_size);  // this rank's samples a step
  const std::int64_t steps_total = steps_per_epoch_ * tc_.epochs;
  net_->train();
  for (std::int64_t s = first; s < steps_per_epoch_; ++s) {
    if (out_of_budget(s)) {  // a checkpoint here, and the run ends; --resume continues from step s
      if (at_.global_step == first_global_)  // stopped by time (a step budget is at least one step)
        throw error("--max-minutes ", job_.max_minutes, " does not fit one step", s + 1 == steps_per_epoch_ ? " and the epoch's validation" : "",
                    " here (about ", elapsed() < 1 ? 1.0 : elapsed(), " s and more): give it more time");
      equalize_buffers();
      checkpoint({epoch, s, at_.global_step, elapsed() + at_.elapsed_s});
      stopped_ = true;
      return;
    }
    const Batch b = loader.next();
    // bf16: the network's bfloat16 copy, loaded from net_ (its outputs, and the cost, in fp32).
    const model::NetOutput out = low_ ? low_->forward(b.depth, b.obs) : net_->forward(b.depth, b.obs);
    const LossTerms l = planner_loss(out.u, out.score, b.in, *b.esdf, mc_.lattice, mc_.limits, job_.weights);
    if (!std::isfinite(l.loss.item<double>()))
      throw error("training diverged at step ", at_.global_step, " (loss is not finite); lower train.learning_rate");
    const double lr = learning_rate_at(tc_, at_.global_step, steps_total);
    for (auto& group : opt_->param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
    opt_->zero_grad();
    l.loss.backward();
    if (low_) low_->to_master();  // the copy's gradients and batch-norm statistics, in fp32
    if (col_) comm_wait_s_ += col_->finish_gradients();  // every rank's mean gradient
    if (tc_.fused) {
      fused_adamw_step(*opt_, tc_.grad_clip_norm);  // saga/train/optimizer.hpp: the same step in one pass
    } else {
      if (tc_.grad_clip_norm > 0) torch::nn::utils::clip_grad_norm_(net_->parameters(), tc_.grad_clip_norm);
      opt_->step();
    }
    ++at_.global_step;
    window_.add(l, out.score, count);
    const double el = elapsed();
    const double rate = (at_.global_step - first_global_) * tc_.batch_size / std::max(el, 1e-9);
    if (at_.global_step % tc_.log_every_steps == 0 || s + 1 == steps_per_epoch_) {
      reduce(window_);  // the row of the whole batches
      if (writer()) {
        log << epoch << "," << at_.global_step << ",train," << window_.csv() << "," << rate << ","
            << el + at_.elapsed_s << "\n";
        log.flush();
      }
      final_train_loss_ = window_.mean(window_.loss);
      window_ = Averages();
    }
    if (progress)
      progress({epoch + 1, tc_.epochs, at_.global_step, steps_total, rate,
                (steps_total - at_.global_step) * tc_.batch_size / std::max(rate, 1e-9), l.loss.item<double>()});
    const bool checkpoint = tc_.checkpoint_every_steps > 0 && at_.global_step % tc_.checkpoint_every_steps == 0;
    if (checkpoint) equalize_buffers();
    if (checkpoint) this->checkpoint({epoch, s + 1, at_.global_step, el + at_.elapsed_s});
  }
}

Averages Trainer::evaluate() {
  Averages a = data_->validate(net_, mc_, tc_, job_.weights, job_.augment, share_);
  reduce(a);
  return a;
}



void Trainer::closed_loop_round(int epoch, bool fly) {
  const std::string dir = job_.run_dir + "/closed-loop";
  char name[40];
  std::snprintf(name, sizeof name, "/epoch-%03d.states", epoch);
  const std::string path = dir + name;
  ClosedLoopRound round;
  // Rank 0 flies the round (or finds its file) and says so; the others read the file then.
  const std::string ready = "closed-loop round " + std::to_string(epoch);
  if (!writer() && fly) col_->await(ready, 24 * 3600.0);
  if (fs::exists(path)) {
    round = load_round(path);
    if (round.epoch != epoch) throw error("closed-loop states '", path, "' are of epoch ", round.epoch, ", not ", epoch);
  } else {
    if (!fly)
      throw error("closed-loop states '", path, "' are missing: the run cannot resume as it flew (start it again "
                  "with a new --out)");
    std::vector<int> maps;
    const std::vector<world::MapSpec> specs = data_->closed_loop_maps(epoch, job_.closed_loop.maps, maps);
    round = job_.collect(net_, epoch, specs);
    net_->train();
    round.maps = maps;
    fs::create_directories(dir);
    save_round(round, path);
    record_round_outcomes(round, dir + "/rounds.csv");
  }
  if (col_ && writer() && fly) col_->announce(ready);
  data_->add_round(std::move(round), job_.closed_loop);
}

TrainSummary Trainer::run(const std::function<void(const TrainProgress&)>& progress) {
  std::ofstream log;
  if (writer()) log.open(log_path_, std::ios::app);
  // The batch-norm statistics over every rank's batch (saga/model/batch_norm.hpp).
  std::unique_ptr<model::BatchNormSync> sync;
  if (col_ && tc_.sync_batch_norm) sync = std::make_unique<model::BatchNormSync>([c = col_](torch::Tensor& t) { c->all_reduce_sum(t); });
  Averages val;
  if (job_.closed_loop.enabled()) {  // a resumed run: the kept rounds before its epoch, from their files
    std::vector<int> before;
    for (int e = 0; e < at_.epoch; ++e)
      if (job_.closed_loop.round_before(e)) before.push_back(e);
    const std::size_t keep = static_cast<std::size_t>(job_.closed_loop.rounds_kept);
    for (std::size_t i = before.size() > keep ? before.size() - keep : 0; i < before.size(); ++i)
      closed_loop_round(before[i], /*fly=*/false);
  }
  for (int epoch = at_.epoch; epoch < tc_.epochs; ++epoch) {
    // The round before this epoch: flown at its start, with the weights of its checkpoint (a run
    // resumed inside the epoch finds the file).
    if (job_.closed_loop.round_before(epoch)) closed_loop_round(epoch, /*fly=*/at_.step_in_epoch == 0 || epoch != at_.epoch);
    run_epoch(epoch, epoch == at_.epoch ? at_.step_in_epoch : 0, log, progress);
    if (stopped_) break;
    equalize_buffers();
    const auto tv = std::chrono::steady_clock::now();
    val = evaluate();
    validation_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - tv).count();
    // Every rank took the same steps: a rank whose weights differ is a defect, not noise.
    if (col_) col_->require_same("weights after epoch " + std::to_string(epoch + 1), weights_digest(net_));
    if (!writer()) continue;
    log << epoch << "," << at_.global_step << ",val," << val.csv() << ",0," << elapsed() + at_.elapsed_s << "\n";
    log.flush();
    checkpoint({epoch + 1, 0, at_.global_step, elapsed() + at_.elapsed_s});
    if (tc_.keep_epoch_models) {
      char name[32];
      std::snprintf(name, sizeof name, "/epoch-%03d.pt", epoch + 1);
      net_->eval();
      model::save_model(net_, job_.run_dir + name, meta_yaml(summary(val), val, epoch + 1));
      net_->train();
    }
  }
  if (stopped_) {  // the checkpoint is written; the model file waits for the run's end
    TrainSummary s = summary(val);
    s.stopped = true;
    if (col_) col_->barrier("the checkpoint");
    return s;
  }
  if (val.n == 0) val = evaluate();
  TrainSummary s = summary(val);
  if (writer()) write_model(s, val);
  if (writer() && !job_.park_path.empty()) {  // the run has ended: nothing of it stays parked
    std::error_code ec;
    fs::remove(job_.park_path, ec);
  }
  if (col_) col_->barrier("the model file");  // no rank leaves before rank 0 has written it
  return s;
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

}  // namespace

TrainSummary train(const TrainJob& job, const std::function<void(const TrainProgress&)>& progress) {
  keep_freed_memory();  // saga/core/allocator.hpp: no page faults for each step's buffers
  if (!job.collective) {
    Trainer trainer(job);
    return trainer.run(progress);
  }
  // A data-parallel run: every rank sets up, then all learn whether all could (a rank whose
  // checkpoint or configuration is wrong ends every rank with its error, not with a timeout).
  std::unique_ptr<Trainer> trainer;
  std::string failure;
  try {
    trainer = std::make_unique<Trainer>(job);
  } catch (const std::exception& e) {
    failure = e.what();
  }
  job.collective->agree("setting up the run", failure);
  trainer->require_same_configuration();
  return trainer->run(progress);
}

}  // namespace saga::train
