// saga dataset, saga train, saga score.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "rank_launcher.hpp"
#include "saga/core/error.hpp"
#include "saga/model/model_config.hpp"
#include "saga/plan/stack/flight_stack.hpp"
#include "saga/sim/episode.hpp"
#include "saga/train/closed_loop_flights.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/distributed.hpp"
#include "saga/train/map_bank.hpp"
#include "saga/train/precision.hpp"
#include "saga/train/trainer.hpp"
#include "saga/world/camera.hpp"

namespace saga::cli {

namespace {

std::string eta(double s) {
  if (!std::isfinite(s) || s < 0 || s > 1e7) return "--";
  std::ostringstream os;
  const long t = static_cast<long>(std::max(0.0, s));
  if (t >= 3600) os << t / 3600 << "h";
  os << std::setw(t >= 3600 ? 2 : 1) << std::setfill('0') << (t / 60) % 60 << "m" << std::setw(2) << t % 60 << "s";
  return os.str();
}

struct DatasetArgs {
  bool bank = false;
  int maps = 10;
  int samples_per_map = 10000;
  std::uint64_t seed = 1;
  std::string out;
  ConfigOptions config;
};

// The progress line of a dataset being made; `what` names it.
void show_dataset_progress(std::chrono::steady_clock::time_point& last, const std::string& what,
                           const train::DatasetProgress& p) {
  if (!progress_due(last, p.samples_done >= p.samples_total)) return;
  const double rate = p.samples_done / std::max(p.elapsed_s, 1e-9);
  std::fprintf(stderr, "\r%s: %d/%d maps  %lld/%lld samples  %.0f samples/s  ETA %s   ", what.c_str(), p.maps_done,
               p.maps_total, static_cast<long long>(p.samples_done), static_cast<long long>(p.samples_total), rate,
               eta(rate > 0 ? (p.samples_total - p.samples_done) / rate : -1.0).c_str());
}

// The map bank of training seed `seed` (section bank), made where it is not complete yet.
void prepare_bank(const Config& config, std::uint64_t seed) {
  const train::BankConfig bc = train::read_bank_config(config);
  const train::MapBank bank(bc, train::bank_geometry(config), world::read_camera(config), seed);
  auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
  bank.prepare(/*training=*/true, [&last](const std::string& what, const train::DatasetProgress& p) {
    show_dataset_progress(last, "map bank, " + what, p);
  });
  std::fprintf(stderr, "\n");
  std::cout << "map bank: " << bc.train_maps << " training maps in " << bank.train_dir() << ", " << bc.val_maps
            << " validation maps in " << bank.val_dir() << "\n";
}

void run_dataset(const DatasetArgs& a) {
  const Config config = load_config(a.config);
  if (a.bank) {
    if (!a.out.empty()) throw error("saga dataset --bank writes into bank.dir (--set bank.dir=...), not --out");
    prepare_bank(config, a.seed);
    return;
  }
  if (a.out.empty()) throw error("saga dataset needs --out (or --bank for the map bank)");
  train::DatasetConfig dc = train::read_dataset_config(config);
  dc.maps = a.maps;
  dc.samples_per_map = a.samples_per_map;
  dc.seed = a.seed;
  auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
  const auto summary = train::generate_dataset(dc, world::read_camera(config), a.out, [&last](const train::DatasetProgress& p) {
    show_dataset_progress(last, "dataset", p);
  });
  std::fprintf(stderr, "\n");
  std::cout << "dataset: " << summary.samples << " samples in " << a.out << " (" << summary.bytes / 1e6 << " MB, "
            << summary.seconds << " s" << (summary.maps_reused ? ", " + std::to_string(summary.maps_reused) + " maps kept from an earlier run" : "")
            << ")\n";
}

struct TrainArgs {
  std::string arch = "saga";
  std::string backbone = "compact";
  std::string data;
  std::string out;
  bool resume = false;
  int epochs = 0;
  int batch = 0;
  std::int64_t max_samples = -1;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::string init;
  ConfigOptions config;
  std::string command_line;
  std::vector<std::string> argv;
  train::DistributedConfig dist;
  int nproc = 0;
  double max_minutes = 0.0;
  std::int64_t max_steps = 0;
  std::string park;
};

// Where the run's steps spent their time (TrainSummary::StepProfile), one line.
void print_step_profile(const train::TrainSummary& summary) {
  const auto& p = summary.step_profile;
  const double total = p.wait_ms + p.forward_ms + p.cost_ms + p.backward_ms + p.optimiser_ms + p.other_ms;
  std::cout << "  a step, " << total << " ms: " << p.wait_ms << " waiting for its batch, " << p.forward_ms
            << " forward, " << p.cost_ms << " cost, " << p.backward_ms << " backward, " << p.optimiser_ms
            << " optimiser, " << p.other_ms << " the rest (logs, checkpoints, validation); the loader's thread "
            << p.loader_cpu_ms << " ms of CPU a batch\n";
}

void run_train(const TrainArgs& a) {
  train::validate(a.dist);
  if (a.nproc > 0) {  // the launcher: the ranks on this machine, each a process of this command
    if (a.dist.enabled()) throw error("--nproc starts the ranks itself: give it without --world-size and --rank");
    std::vector<std::string> extra;
    const Config config = load_config(a.config);
    if (train::read_train_config(config).threads == 0)  // every rank its share of the cores
      extra = {"--set", "train.threads=" + std::to_string(std::max(1u, std::thread::hardware_concurrency() /
                                                                         static_cast<unsigned>(a.nproc)))};
    if (launch_ranks(a.argv, a.nproc, a.dist.timeout_s, extra) == kExitStoppedEarly) {
      std::cout << "train: every rank stopped at the run's checkpoint by the budget (--max-steps). Continue it with:\n  "
                << a.command_line << (a.resume ? "" : " --resume") << "\n";
      throw StoppedEarly();
    }
    return;
  }
  // A rank of a data-parallel run: it joins first, so that a rank missing is named before the
  // bank is made.
  std::unique_ptr<train::Collective> collective;
  if (a.dist.enabled()) collective = std::make_unique<train::Collective>(a.dist);
  const bool rank0 = !collective || collective->rank() == 0;
  Config config = load_config(a.config);
  config.set("model.arch=" + a.arch);
  config.set("model.backbone=" + a.backbone);
  model::ModelConfig mc = model::read_model_config(config);
  train::TrainConfig tc = train::read_train_config(config);
  if (a.epochs > 0) tc.epochs = a.epochs;
  if (a.batch > 0) tc.batch_size = a.batch;
  if (a.max_samples >= 0) tc.max_samples = a.max_samples;
  if (a.seed_given) tc.seed = a.seed;
  if (!a.init.empty()) tc.init_from = a.init;
  train::TrainJob job;
  job.model = mc;
  job.train = tc;
  job.weights = train::read_cost_weights(config);
  job.augment = train::read_augment_config(config);
  job.data_dir = a.data;
  job.run_dir = a.out;
  job.resume = a.resume;
  job.command_line = a.command_line;
  job.bank = train::read_bank_config(config);
  job.bank_geometry = train::bank_geometry(config);
  job.camera = world::read_camera(config);
  job.closed_loop = train::read_closed_loop_config(config);
  if (job.closed_loop.enabled()) job.collect = train::make_closed_loop_collector(train::read_closed_loop_flights(config));
  job.collective = collective.get();
  job.max_minutes = a.max_minutes;
  job.max_steps = a.max_steps;
  job.park_path = a.park;
  // A CPU without bfloat16 instructions refuses train.precision: bf16 before the bank is made.
  train::require_precision(train::parse_precision(tc.precision), train::cpu_bf16_instructions());
  if (a.data.empty()) {  // the map bank: made first (once; resumable); by rank 0 in a data-parallel run
    if (rank0) prepare_bank(config, tc.seed);
    if (collective && rank0) collective->announce("the map bank");
    if (collective && !rank0) collective->await("the map bank", 24 * 3600.0);
  }
  const auto summary = train::train(job, [rank0](const train::TrainProgress& p) {
    if (!rank0) return;
    static auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
    if (!progress_due(last, p.step >= p.steps_total)) return;
    const int width = 24;
    const int filled = static_cast<int>(width * p.step / std::max<std::int64_t>(1, p.steps_total));
    std::fprintf(stderr, "\r[%s%s] epoch %d/%d  step %lld/%lld  %.0f samples/s  loss %.4f  ETA %s   ",
                 std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), p.epoch, p.epochs,
                 static_cast<long long>(p.step), static_cast<long long>(p.steps_total), p.samples_per_s, p.loss,
                 eta(p.eta_s).c_str());
  });
  if (!rank0) {
    if (summary.stopped) throw StoppedEarly();
    return;
  }
  std::fprintf(stderr, "\n");
  if (summary.stopped) {
    // The same command with --resume continues it (exactly: the weights of a run in one go).
    // (A rank of a data-parallel run prints the launching command's continuation itself.)
    std::string again = a.dist.enabled() ? "the same command with --resume" : a.command_line;
    if (!a.resume && !a.dist.enabled()) again += " --resume";
    std::cout << "train: stopped at a checkpoint by the budget (--max-minutes / --max-steps) at step " << summary.steps
              << " of " << summary.steps_total << ", after " << summary.seconds << " s; " << a.out
              << "/checkpoint.pt holds the run" << (a.park.empty() ? "" : " (and " + a.park + ", to commit)")
              << ". Continue it with:\n  " << again << "\n";
    print_step_profile(summary);
    throw StoppedEarly();
  }
  std::cout << "train: " << a.arch << " (" << a.backbone << "), " << summary.steps << " steps, "
            << summary.samples_per_s << " samples/s, " << summary.seconds << " s\n"
            << "  final train loss " << summary.final_train_loss << ", validation loss " << summary.final_val_loss
            << " (safety " << summary.final_val_safety << ", goal " << summary.final_val_goal << ")\n"
            << "  held out: top-1 " << 100.0 * summary.final_val_ranking.top1_rate() << "%, safe choice "
            << 100.0 * summary.final_val_ranking.safe_choice_rate() << "%, collision choice "
            << 100.0 * summary.final_val_ranking.collision_choice_rate() << "% of "
            << summary.final_val_ranking.samples << " samples\n"
            << "  model -> " << summary.model_path << "\n";
  print_step_profile(summary);
  if (summary.world_size > 1)
    std::cout << "  data-parallel: " << summary.world_size << " ranks, " << summary.allreduce_bytes_per_step
              << " bytes all-reduced a step in " << summary.buckets << " buckets, "
              << 1e3 * summary.comm_wait_s_per_step << " ms a step waiting for them after the backward pass\n";
}

struct ScoreArgs {
  std::vector<std::string> models;
  std::string data;
  bool all = false;
  std::int64_t max_samples = -1;
  ConfigOptions config;
};

// The offline measure of the score head, one line per model: the paper's selection (lowest
// predicted score) judged by the true J of the 15 candidates.
void run_score(const ScoreArgs& a) {
  const Config config = load_config(a.config);
  train::ScoreJob job;
  job.data_dir = a.data;
  job.all_samples = a.all;
  job.train = train::read_train_config(config);
  if (a.max_samples >= 0) job.train.max_samples = a.max_samples;
  job.weights = train::read_cost_weights(config);
  job.augment = train::read_augment_config(config);
  job.bank = train::read_bank_config(config);
  job.bank_geometry = train::bank_geometry(config);
  job.camera = world::read_camera(config);
  if (a.all && a.data.empty()) throw error("saga score --all needs --data (the map bank's validation maps are all held out)");
  std::cout << "held out: "
            << (a.data.empty() ? "the map bank's " + std::to_string(job.bank.val_maps) + " validation maps (bank.val_seed " +
                                     std::to_string(job.bank.val_seed) + ")"
                               : (a.all ? "every sample of " : "the validation split of ") + a.data)
            << "\n| model | samples | top-1 | top-3 | mean regret | safe choice | collision choice | lowest J unsafe | score loss | mean J |\n"
               "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
            << std::flush;
  train::score_models(a.models, job, [](const std::string& m, const train::ScoreReport& r) {
    char line[512];
    std::snprintf(line, sizeof(line), "| %s | %lld | %.1f%% | %.1f%% | %.4f | %.2f%% | %.2f%% | %.2f%% | %.4f | %.4f |\n",
                  m.c_str(), static_cast<long long>(r.samples), 100.0 * r.ranking.top1_rate(),
                  100.0 * r.ranking.top3_rate(), r.ranking.mean_regret(), 100.0 * r.ranking.safe_choice_rate(),
                  100.0 * r.ranking.collision_choice_rate(), 100.0 * r.ranking.best_j_unsafe_rate(), r.score_loss,
                  r.mean_cost);
    std::cout << line << std::flush;
  });
}

}  // namespace

void register_dataset(CLI::App& app) {
  auto a = std::make_shared<DatasetArgs>();
  auto* cmd = app.add_subcommand("dataset", "generate a training set: maps, ESDFs, poses and depth images");
  cmd->add_option("--maps", a->maps, "number of random maps")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--samples-per-map", a->samples_per_map, "poses per map")->capture_default_str()->check(CLI::Range(1, 10000000));
  cmd->add_option("--seed", a->seed, "seed (same seed, same dataset; with --bank: the training seed)")->capture_default_str()->check(seed_check());
  cmd->add_option("--out", a->out, "output folder (an interrupted run is completed)");
  cmd->add_flag("--bank", a->bank, "make the map bank saga train uses without --data (section bank, into bank.dir)");
  add_config_options(*cmd, a->config);
  cmd->callback([a]() { run_dataset(*a); });
}

void register_train(CLI::App& app, int argc, char** argv) {
  auto a = std::make_shared<TrainArgs>();
  a->command_line = joined_command_line(argc, argv);
  a->argv.assign(argv, argv + argc);
  auto* cmd = app.add_subcommand("train", "train a planner network through the differentiable trajectory cost");
  cmd->add_option("--arch", a->arch, "saga, saga-noppe or yopo")->capture_default_str();
  cmd->add_option("--backbone", a->backbone, "compact, resnet14 or resnet18")->capture_default_str();
  cmd->add_option("--data", a->data, "dataset folder (saga dataset); default: the map bank (section bank)");
  cmd->add_option("--out", a->out, "run folder: log.csv, checkpoint.pt, model.pt, manifest.yaml")->required();
  cmd->add_flag("--resume", a->resume, "continue from the run folder's checkpoint");
  cmd->add_option("--epochs", a->epochs, "epochs (default: train.epochs)")->check(CLI::Range(1, 100000));
  cmd->add_option("--batch", a->batch, "batch size (default: train.batch_size)")->check(CLI::Range(1, 65536));
  cmd->add_option("--max-samples", a->max_samples, "use only the first N samples")->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40));
  cmd->add_option("--seed", a->seed, "training seed")->check(seed_check())->each([a](const std::string&) { a->seed_given = true; });
  cmd->add_option("--init", a->init, "start from this model file's weights (fine-tuning; default train.init_from)");
  cmd->add_option("--world-size", a->dist.world_size, "data-parallel: the number of ranks (processes) of the run")
      ->check(CLI::Range(1, 65536));
  cmd->add_option("--rank", a->dist.rank, "data-parallel: this process's rank, 0 .. world size - 1 (rank 0 writes)")
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--master", a->dist.master, "data-parallel: HOST:PORT of rank 0's store (rendezvous)")
      ->capture_default_str();
  cmd->add_option("--dist-timeout", a->dist.timeout_s, "data-parallel: seconds a rank waits for the others")
      ->capture_default_str();
  cmd->add_option("--nproc", a->nproc, "data-parallel on this machine: start N ranks (127.0.0.1, a free port)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--max-minutes", a->max_minutes,
                  "stop at a checkpoint before this many minutes (then --resume; exit code 75)")
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_option("--max-steps", a->max_steps, "stop at a checkpoint after this many steps of this invocation (then --resume; exit code 75)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 40));
  cmd->add_option("--park", a->park,
                  "also keep every checkpoint, with the log, in this one file (at most 8 MB: commit it; a fresh clone "
                  "continues with --resume; deleted when the run ends)");
  add_config_options(*cmd, a->config);
  cmd->callback([a]() { run_train(*a); });
}

void register_score(CLI::App& app) {
  auto a = std::make_shared<ScoreArgs>();
  auto* cmd = app.add_subcommand(
      "score", "the offline measure of the score head: top-1, top-3, regret, safe- and collision-choice rates of the lowest predicted score");
  cmd->add_option("--model", a->models, "model file(s) (saga train); repeat or separate by commas")
      ->required()
      ->delimiter(',');
  cmd->add_option("--data", a->data, "dataset folder (saga dataset); default: the map bank's validation maps");
  cmd->add_flag("--all", a->all, "every sample, not only the validation split that saga train holds out");
  cmd->add_option("--max-samples", a->max_samples, "the first N samples, as saga train --max-samples")->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40));
  add_config_options(*cmd, a->config);
  cmd->callback([a]() { run_score(*a); });
}

}  // namespace saga::cli
