// saga select: the epoch of a training run to ship, chosen on validation data only (docs/training.md,
// "Choosing the epoch to ship"): the run's held-out rows in log.csv, or flights of every kept epoch
// on maps of a seed range no benchmark of results/ flies.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saga/bench/episode_record.hpp"
#include "saga/bench/evaluation.hpp"
#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "saga/train/selection.hpp"

namespace saga::cli {

namespace {

// Map seeds of the selection's flights: episode e flies the pillar map of this + e. The benchmarks of
// results/ fly seeds 1000-1049 and 5000-5029, the demo 1043.
constexpr std::uint64_t kSelectionSeed = 2000000;

struct SelectArgs {
  std::string run;
  std::string by = "heldout";
  int episodes = 20;
  std::string speeds = "2,3,4";
  std::uint64_t seed = kSelectionSeed;
  int threads = 0;
  ConfigOptions config;
  std::string command_line;
};

// The identity of the selection's flights: the models (their sizes and times: a run trained again in
// the folder is not resumed as the old one), the maps and the configuration.
std::string flights_identity(const SelectArgs& a, const Config& config, const std::vector<train::EpochCandidate>& candidates) {
  std::string id = "select speeds=" + a.speeds + " episodes=" + std::to_string(a.episodes) + " seed=" + std::to_string(a.seed) + "\n";
  for (const auto& k : candidates) {
    const std::string path = a.run + "/" + k.name + ".pt";
    id += k.name + " " + std::to_string(std::filesystem::file_size(path)) + " " +
          std::to_string(std::filesystem::last_write_time(path).time_since_epoch().count()) + "\n";
  }
  return id + config.dump();
}

void fly_candidates(const SelectArgs& a, const Config& config, std::vector<train::EpochCandidate>& candidates,
                    const std::string& journal) {
  bench::EvalConfig c;
  c.planners.clear();  // not the benchmark's default three
  for (const auto& k : candidates) c.planners.push_back(k.name);
  c.speeds = parse_numbers(a.speeds, "--speeds", 1, 100);
  c.episodes = a.episodes;
  c.seed = a.seed;
  c.threads = a.threads;
  const plan::FlightStackConfig stack = plan::read_flight_stack_config(config, a.run);
  const auto factory = [&stack](const std::string& name, double speed) {
    return plan::make_flight_planner(name, stack, speed);
  };
  for (const auto& n : c.planners) factory(n, c.speeds.front());  // a damaged model fails before any flight
  // Resumable as saga eval is: each flight journalled as it ends.
  c.journal_path = journal;
  c.journal_identity = flights_identity(a, config, candidates);
  if (std::filesystem::exists(journal)) std::fprintf(stderr, "select: resuming from %s\n", journal.c_str());
  auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
  std::vector<bench::EpisodeRecord> records;
  try {
    records = bench::run_evaluation(c, config, factory, [&last](const bench::EvalProgress& p) {
      if (!progress_due(last, p.done >= p.total)) return;
      std::fprintf(stderr, "\rselect: %d/%d flights  %.0f s   ", p.done, p.total, p.elapsed_s);
    });
  } catch (const Error& e) {
    if (!std::filesystem::exists(journal)) throw;
    throw error("select: the flights' journal '", journal, "' is not this selection's (other models, maps or ",
                "configuration): delete it to fly this one (", e.what(), ")");
  }
  std::fprintf(stderr, "\n");
  for (const auto& r : records)
    for (auto& k : candidates)
      if (k.name == r.planner) {
        ++k.flights;
        k.successes += r.outcome == sim::EpisodeOutcome::kSuccess;
        k.collisions += r.outcome == sim::EpisodeOutcome::kCollision;
        k.timeouts += r.outcome == sim::EpisodeOutcome::kTimeout;
      }
}

void run_select(const SelectArgs& a, const CLI::App& cmd) {
  const bool flights = a.by == "flights";
  if (a.by != "heldout" && !flights)
    throw error("--by must be heldout (the lowest held-out collision choice) or flights (the most successes), got '", a.by, "'");
  if (!flights)
    for (const char* o : {"--episodes", "--speeds", "--seed", "--threads"})
      if (cmd.count(o) > 0) throw error(o, " is for --by flights; --by heldout flies nothing");
  // The benchmark protocol's maps (results/main, results/dense: seed 1000 and the next 50) never choose.
  constexpr std::uint64_t kBenchmarkSeed = 1000, kBenchmarkEpisodes = 50;
  if (a.seed > (std::uint64_t{1} << 62))
    throw error("--seed ", a.seed, " is out of range [0, 2^62]");
  if (flights && a.seed < kBenchmarkSeed + kBenchmarkEpisodes && a.seed + static_cast<std::uint64_t>(a.episodes) > kBenchmarkSeed)
    throw error("--seed ", a.seed, " with --episodes ", a.episodes, " flies maps of the benchmark (seeds ", kBenchmarkSeed, "-",
                kBenchmarkSeed + kBenchmarkEpisodes - 1, ", results/main and results/dense): the test maps never choose a model");
  if (!std::filesystem::is_directory(a.run)) throw error("--run '", a.run, "' is not a folder (a saga train --out folder)");
  const std::string log = a.run + "/log.csv";
  if (!std::filesystem::is_regular_file(log)) throw error("'", a.run, "' has no log.csv: it is not a saga train --out folder");
  bool partial = false;
  const auto rows = train::read_validation_rows(log, &partial);
  if (partial) std::fprintf(stderr, "select: the last line of %s is still being written: left out\n", log.c_str());
  std::vector<train::EpochCandidate> candidates;
  for (auto k : train::kept_epochs(a.run)) {
    const auto it = rows.find(k.epoch - 1);
    if (it == rows.end()) {
      std::fprintf(stderr, "select: %s.pt has no validation row in log.csv: left out\n", k.name.c_str());
      continue;
    }
    k.val_loss = it->second.loss;
    k.val_collision = it->second.collision_choice;
    candidates.push_back(k);
  }
  if (candidates.empty())
    throw error("'", a.run, "' keeps no epoch-NNN.pt with a validation row in its log.csv: train with --set "
                "train.keep_epoch_models=true to choose among epochs");
  const Config config = load_config(a.config);
  const std::string journal = a.run + "/select.partial.jsonl";
  if (flights) fly_candidates(a, config, candidates, journal);
  const size_t chosen = train::choose_epoch(candidates, flights ? train::SelectBy::kFlights : train::SelectBy::kHeldOut);
  // The choice is a model that loads (a damaged file is not announced as the one to ship).
  plan::make_flight_planner(candidates[chosen].name, plan::read_flight_stack_config(config, a.run), 0.0);

  std::ostringstream csv, table;
  csv << "epoch,model,val_loss,val_collision_choice,flights,successes,collisions,timeouts,chosen\n";
  table << "| epoch | validation loss | collision choice | flights | success | collisions / timeouts |\n"
        << "|---:|---:|---:|---:|---:|---|\n";
  for (size_t i = 0; i < candidates.size(); ++i) {
    const auto& k = candidates[i];
    const bool is = i == chosen;
    char line[256];
    std::snprintf(line, sizeof line, "%d,%s.pt,%.6f,%.6f,%d,%d,%d,%d,%d\n", k.epoch, k.name.c_str(), k.val_loss,
                  k.val_collision, k.flights, k.successes, k.collisions, k.timeouts, is ? 1 : 0);
    csv << line;
    if (k.flights > 0)
      std::snprintf(line, sizeof line, "| %s%d%s | %.4f | %.2f%% | %d | %.1f%% | %d / %d |\n", is ? "**" : "", k.epoch,
                    is ? "**" : "", k.val_loss, 100 * k.val_collision, k.flights, 100.0 * k.successes / k.flights,
                    k.collisions, k.timeouts);
    else
      std::snprintf(line, sizeof line, "| %s%d%s | %.4f | %.2f%% | | | |\n", is ? "**" : "", k.epoch, is ? "**" : "",
                    k.val_loss, 100 * k.val_collision);
    table << line;
  }
  const std::string out = a.run + "/selection.csv";
  write_file_atomically(out, csv.str());
  std::filesystem::remove(journal);  // the flights are in selection.csv now
  std::cout << table.str();
  if (flights && candidates.size() >= 3) {
    std::vector<double> collision, success;
    for (const auto& k : candidates) collision.push_back(-k.val_collision), success.push_back(k.successes);
    const double r = train::spearman(collision, success);
    if (std::isnan(r))
      std::printf("Spearman rank correlation of the held-out collision choice with flight success: undefined over %zu "
                  "epochs (one of them the same for every epoch)\n", candidates.size());
    else
      std::printf("Spearman rank correlation of the held-out collision choice with flight success: %.3f over %zu "
                  "epochs (1: the lower the collision choice, the more successes, epoch for epoch)\n", r, candidates.size());
  }
  std::printf("chosen (%s): %s/%s.pt (epoch %d); every candidate -> %s\n",
              flights ? "the most successes on the selection's maps" : "the lowest held-out collision choice",
              a.run.c_str(), candidates[chosen].name.c_str(), candidates[chosen].epoch, out.c_str());
}

}  // namespace

void register_select(CLI::App& app, int argc, char** argv) {
  auto a = std::make_shared<SelectArgs>();
  a->command_line = joined_command_line(argc, argv);
  auto* cmd = app.add_subcommand(
      "select", "choose the epoch of a training run to ship on validation data only (never the benchmark's maps)");
  cmd->add_option("--run", a->run, "a saga train --out folder run with train.keep_epoch_models=true")->required();
  cmd->add_option("--by", a->by, "heldout: the lowest collision choice of log.csv's validation rows; flights: the most "
                                 "successes flying each kept epoch alone on the selection's maps")
      ->capture_default_str();
  cmd->add_option("--episodes", a->episodes, "with --by flights: maps per speed")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--speeds", a->speeds, "with --by flights: maximum speeds (m/s)")->capture_default_str();
  cmd->add_option("--seed", a->seed, "with --by flights: episode e flies the pillar map of seed + e (refused where it "
                                     "meets the benchmark's seeds 1000-1049)")
      ->capture_default_str()
      ->check(seed_check());
  cmd->add_option("--threads", a->threads, "with --by flights: parallel flights (0 = all cores)")->capture_default_str()->check(CLI::Range(0, 1024));
  add_config_options(*cmd, a->config);
  cmd->callback([a, cmd]() { run_select(*a, *cmd); });
}

}  // namespace saga::cli
