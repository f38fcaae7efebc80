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
#include "batch.hpp"
#include "checkpoint.hpp"
#include "evaluation.hpp"
#include "rank_sums.hpp"
#include "training_data.hpp"
#include "training_run.hpp"

namespace saga::train::detail {

namespace fs = std::filesystem;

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

namespace {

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

}  // namespace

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
      // A fresh clone: the run folder from the park file (copied atomically), the log
      // from inside it.
      const std::string log = checkpoint_log(job_.park_path);
      write_file_atomically(ckpt_, read_file(job_.park_path, "the park file"));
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
  net_->set_fused_norm(tc_.fused_norm);
  net_->set_blocked_layout(tc_.blocked_layout);
  if (precision_ == Precision::kBf16) low_ = std::make_unique<Bf16Step>(net_, mc_, !tc_.fused, tc_.fused_norm);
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
      spent_.loader_cpu += loader.cpu_seconds();
      return;
    }
    using Clock = std::chrono::steady_clock;
    const auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    const auto t0 = Clock::now();
    const Batch b = loader.next();
    const auto t1 = Clock::now();
    // bf16: the network's bfloat16 copy, loaded from net_ (its outputs, and the cost, in fp32).
    const model::NetOutput out = low_ ? low_->forward(b.depth, b.obs) : net_->forward(b.depth, b.obs);
    const auto t2 = Clock::now();
    const LossTerms l = planner_loss(out.u, out.score, b.in, *b.esdf, mc_.lattice, mc_.limits, job_.weights);
    if (!std::isfinite(l.loss.item<double>()))
      throw error("training diverged at step ", at_.global_step, " (loss is not finite); lower train.learning_rate");
    const double lr = learning_rate_at(tc_, at_.global_step, steps_total);
    for (auto& group : opt_->param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
    opt_->zero_grad();
    const auto t3 = Clock::now();
    l.loss.backward();
    if (low_) low_->to_master();  // the copy's gradients and batch-norm statistics, in fp32
    if (col_) comm_wait_s_ += col_->finish_gradients();  // every rank's mean gradient
    const auto t4 = Clock::now();
    if (tc_.fused) {
      fused_adamw_step(*opt_, tc_.grad_clip_norm);  // saga/train/optimizer.hpp: the same step in one pass
    } else {
      if (tc_.grad_clip_norm > 0) torch::nn::utils::clip_grad_norm_(net_->parameters(), tc_.grad_clip_norm);
      opt_->step();
    }
    const auto t5 = Clock::now();
    spent_.wait += seconds(t0, t1);
    spent_.forward += seconds(t1, t2);
    spent_.cost += seconds(t2, t3);
    spent_.backward += seconds(t3, t4);
    spent_.optimiser += seconds(t4, t5);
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
  spent_.loader_cpu += loader.cpu_seconds();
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

}  // namespace saga::train::detail

namespace saga::train {

using detail::Trainer;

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
