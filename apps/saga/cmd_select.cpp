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
#include <map>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saga/bench/episode_record.hpp"
#include "saga/bench/evaluation.hpp"
#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/plan/stack/flight_planner.hpp"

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

struct Candidate {
  int epoch = 0;     // 1-based, as in the file's name
  std::string name;  // epoch-NNN: the model file RUN/epoch-NNN.pt
  double val_loss = NAN, val_collision = NAN;
  int flights = 0, successes = 0, collisions = 0, timeouts = 0;
};

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

double parse_field(const std::string& text, const std::string& what) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw error(what, " is '", text, "', not a finite number");
}

// The last validation row of each epoch of RUN/log.csv (a resumed run may repeat one): 0-based
// epoch -> {loss, collision choice}.
std::map<int, std::pair<double, double>> validation_rows(const std::string& path) {
  std::istringstream in(read_file(path, "training log"));
  std::string line;
  if (!std::getline(in, line)) throw error("'", path, "' is empty: it is not a saga train log.csv");
  const std::vector<std::string> header = split_csv_line(line);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw error("'", path, "' has no column '", name, "': it is not a saga train log.csv");
    return static_cast<size_t>(it - header.begin());
  };
  const size_t epoch = column("epoch"), split = column("split"), loss = column("loss"),
               collision = column("collision_choice");
  std::map<int, std::pair<double, double>> rows;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const std::vector<std::string> f = split_csv_line(line);
    const std::string where = "'" + path + "' line " + std::to_string(n);
    if (f.size() != header.size())
      throw error(where, " has ", f.size(), " fields, the header ", header.size());
    if (f[split] != "val") continue;
    const double e = parse_field(f[epoch], where + "'s epoch");
    if (e < 0 || e != std::floor(e) || e > 1e6) throw error(where, "'s epoch is ", f[epoch], ", not an epoch number");
    rows[static_cast<int>(e)] = {parse_field(f[loss], where + "'s loss"), parse_field(f[collision], where + "'s collision_choice")};
  }
  return rows;
}

// RUN/epoch-NNN.pt, in epoch order.
std::vector<Candidate> kept_epochs(const std::string& run) {
  std::vector<Candidate> out;
  for (const auto& entry : std::filesystem::directory_iterator(run)) {
    const std::string file = entry.path().filename().string();
    int n = 0;
    char tail = 0;
    if (file.size() != 12 || std::sscanf(file.c_str(), "epoch-%3d.p%c", &n, &tail) != 2 || tail != 't' || n < 1) continue;
    Candidate c;
    c.epoch = n;
    c.name = file.substr(0, 9);
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.epoch < b.epoch; });
  return out;
}

// Average ranks (1 = smallest), ties sharing their mean rank.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  for (size_t i = 0; i < v.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * static_cast<double>(i + j) + 1.0;
    i = j + 1;
  }
  return r;
}

// Spearman's rank correlation of a and b (NaN when either is constant).
double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += ra[i] / n, mb += rb[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : NAN;
}

void fly_candidates(const SelectArgs& a, std::vector<Candidate>& candidates) {
  const Config config = load_config(a.config);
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
  c.journal_path = a.run + "/select.partial.jsonl";
  std::string names;
  for (const auto& n : c.planners) names += n + ",";
  c.journal_identity = "select planners=" + names + " speeds=" + a.speeds + " episodes=" + std::to_string(a.episodes) +
                       " seed=" + std::to_string(a.seed) + "\n" + config.dump();
  if (std::filesystem::exists(c.journal_path)) std::fprintf(stderr, "select: resuming from %s\n", c.journal_path.c_str());
  auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
  const std::vector<bench::EpisodeRecord> records =
      bench::run_evaluation(c, config, factory, [&last](const bench::EvalProgress& p) {
        if (!progress_due(last, p.done >= p.total)) return;
        std::fprintf(stderr, "\rselect: %d/%d flights  %.0f s   ", p.done, p.total, p.elapsed_s);
      });
  std::fprintf(stderr, "\n");
  for (const auto& r : records)
    for (auto& k : candidates)
      if (k.name == r.planner) {
        ++k.flights;
        k.successes += r.outcome == sim::EpisodeOutcome::kSuccess;
        k.collisions += r.outcome == sim::EpisodeOutcome::kCollision;
        k.timeouts += r.outcome == sim::EpisodeOutcome::kTimeout;
      }
  std::filesystem::remove(c.journal_path);
}

void run_select(const SelectArgs& a) {
  if (a.by != "heldout" && a.by != "flights")
    throw error("--by must be heldout (the lowest held-out collision choice) or flights (the most successes), got '", a.by, "'");
  if (!std::filesystem::is_directory(a.run)) throw error("--run '", a.run, "' is not a folder (a saga train --out folder)");
  const std::string log = a.run + "/log.csv";
  if (!std::filesystem::exists(log)) throw error("'", a.run, "' has no log.csv: it is not a saga train --out folder");
  const auto rows = validation_rows(log);
  std::vector<Candidate> candidates = kept_epochs(a.run);
  if (candidates.empty())
    throw error("'", a.run, "' keeps no epoch-NNN.pt: train with --set train.keep_epoch_models=true to choose among epochs");
  std::vector<Candidate> with_rows;
  for (auto& k : candidates) {
    const auto it = rows.find(k.epoch - 1);
    if (it == rows.end()) {
      std::fprintf(stderr, "select: %s has no validation row in log.csv: left out\n", k.name.c_str());
      continue;
    }
    k.val_loss = it->second.first;
    k.val_collision = it->second.second;
    with_rows.push_back(k);
  }
  if (with_rows.empty()) throw error("no kept epoch of '", a.run, "' has a validation row in its log.csv");
  candidates = std::move(with_rows);
  if (a.by == "flights") fly_candidates(a, candidates);

  // The rule: held-out, the lowest collision choice (ties: the lower validation loss); flights,
  // the most successes (ties: the held-out rule). A later epoch wins what is left.
  const auto better = [&a](const Candidate& x, const Candidate& y) {
    if (a.by == "flights" && x.successes != y.successes) return x.successes > y.successes;
    if (x.val_collision != y.val_collision) return x.val_collision < y.val_collision;
    if (x.val_loss != y.val_loss) return x.val_loss < y.val_loss;
    return x.epoch > y.epoch;
  };
  const Candidate* chosen = &candidates.front();
  for (const auto& k : candidates)
    if (better(k, *chosen)) chosen = &k;

  std::ostringstream csv, table;
  csv << "epoch,model,val_loss,val_collision_choice,flights,successes,collisions,timeouts,chosen\n";
  table << "| epoch | validation loss | collision choice | flights | success | collisions / timeouts |\n"
        << "|---:|---:|---:|---:|---:|---|\n";
  for (const auto& k : candidates) {
    const bool is = &k == chosen;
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
  std::cout << table.str();
  if (a.by == "flights" && candidates.size() >= 3) {
    std::vector<double> collision, success;
    for (const auto& k : candidates) collision.push_back(-k.val_collision), success.push_back(k.successes);
    const double r = spearman(collision, success);
    if (std::isnan(r))
      std::printf("Spearman rank correlation of the held-out collision choice with flight success: undefined over %zu "
                  "epochs (one of them the same for every epoch)\n", candidates.size());
    else
      std::printf("Spearman rank correlation of the held-out collision choice (lower ranked higher) with flight "
                  "success: %.3f over %zu epochs\n", r, candidates.size());
  }
  std::printf("chosen (%s): %s/%s.pt (epoch %d); every candidate -> %s\n",
              a.by == "flights" ? "the most successes on the selection's maps" : "the lowest held-out collision choice",
              a.run.c_str(), chosen->name.c_str(), chosen->epoch, out.c_str());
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
  cmd->add_option("--seed", a->seed, "with --by flights: episode e flies the pillar map of seed + e (no benchmark of results/ flies these)")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "parallel flights (0 = all cores)")->capture_default_str()->check(CLI::Range(0, 1024));
  add_config_options(*cmd, a->config);
  cmd->callback([a]() { run_select(*a); });
}

}  // namespace saga::cli
