#include "saga/bench/evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <tuple>

#include "journal.hpp"
#include "saga/core/error.hpp"
#include "saga/core/parallel.hpp"
#include "saga/world/generators.hpp"

namespace saga::bench {

using detail::Journal;

void record_flight(const sim::EpisodeResult& res, const sim::EpisodeConfig& ec, EpisodeRecord& r) {
  r.outcome = res.outcome;
  r.metrics = res.metrics;
  r.sim_time_s = res.end_time_s;
  r.plans = res.plans;
  r.measured_starts = res.measured_starts;
  r.dropped_frames = res.dropped_frames;
  r.stalls = res.stalls;
  const int stride = std::max(1, static_cast<int>(std::lround(ec.control_rate_hz / 5.0)));
  r.path.clear();
  for (size_t i = 0; i < res.trace.size(); i += static_cast<size_t>(stride)) r.path.push_back(res.trace[i].position);
  r.path.push_back(res.trace.back().position);
}

EpisodeSetup::EpisodeSetup(const Config& sim_config)
    : simulator(sim_config),
      pillars(world::read_pillars(sim_config.section("pillars"), sim_config.source() + ": pillars")) {}

world::MapSpec EpisodeSetup::map(std::uint64_t map_seed) const { return world::generate_pillars(pillars, map_seed); }

sim::EpisodeResult EpisodeSetup::fly(plan::Planner& planner, double speed, const world::MapSpec& map,
                                     const sim::PlanObserver& observer) const {
  return simulator.fly(world::GeometricWorld(map), planner, speed, observer);
}

std::vector<EpisodeRecord> run_evaluation(const EvalConfig& c, const Config& sim_config, const PlannerFactory& factory,
                                          const std::function<void(const EvalProgress&)>& progress) {
  if (c.planners.empty() || c.speeds.empty() || c.episodes < 1)
    throw error("evaluation needs at least one planner, one speed and one episode");
  if (c.episodes > 1000000) throw error("--episodes ", c.episodes, " is out of range [1, 1000000]");
  if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count)
    throw error("--shard I/N needs 0 <= I < N, got ", c.shard_index, "/", c.shard_count);
  struct Job {
    std::string planner;
    double speed;
    int episode;
  };
  std::vector<Job> jobs;
  for (int e = 0; e < c.episodes; ++e) {
    if (e % c.shard_count != c.shard_index) continue;
    for (double v : c.speeds)
      for (const auto& p : c.planners) jobs.push_back({p, v, e});
  }
  const EpisodeSetup setup(sim_config);
  for (double v : c.speeds) setup.simulator.episode_at(v);  // every speed refused by name before any flight starts
  std::vector<EpisodeRecord> records(jobs.size());
  // The episodes a journal already holds are taken from it; the rest are flown.
  std::unique_ptr<Journal> journal;
  std::vector<int> todo;
  {
    if (!c.journal_path.empty()) journal = std::make_unique<Journal>(c.journal_path, c.journal_identity);
    std::map<std::tuple<std::string, double, int>, const EpisodeRecord*> held;
    if (journal)
      for (const auto& r : journal->records()) held[{r.planner, r.speed, r.episode}] = &r;
    for (size_t k = 0; k < jobs.size(); ++k) {
      const auto it = held.find({jobs[k].planner, jobs[k].speed, jobs[k].episode});
      if (it != held.end() && it->second->map_seed == c.seed + static_cast<std::uint64_t>(jobs[k].episode))
        records[k] = *it->second;
      else
        todo.push_back(static_cast<int>(k));
    }
  }
  std::atomic<int> done{static_cast<int>(jobs.size() - todo.size())};
  const auto t0 = std::chrono::steady_clock::now();
  const auto report = [&] {
    if (progress)
      progress({done.load(), static_cast<int>(jobs.size()),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
  };
  // One planner per (name, speed) and worker: networks are not shared between threads.
  const int threads = std::min(resolve_threads(c.threads), std::max(1, static_cast<int>(todo.size())));
  std::vector<std::map<std::pair<std::string, double>, std::unique_ptr<plan::Planner>>> planners(
      static_cast<size_t>(threads));
  const auto fly = [&](int i, int worker) {
    const int k = todo[static_cast<size_t>(i)];
    const Job& j = jobs[static_cast<size_t>(k)];
    try {
      auto& planner = planners[static_cast<size_t>(worker)][{j.planner, j.speed}];
      if (!planner) planner = factory(j.planner, j.speed);
      const auto w0 = std::chrono::steady_clock::now();
      EpisodeRecord r;
      r.planner = j.planner;
      r.speed = j.speed;
      r.episode = j.episode;
      r.map_seed = c.seed + static_cast<std::uint64_t>(j.episode);
      record_flight(setup.fly(*planner, j.speed, setup.map(r.map_seed)), setup.simulator.episode_at(j.speed), r);
      r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      if (journal) journal->append(r);
      records[static_cast<size_t>(k)] = std::move(r);
      ++done;
    } catch (const std::exception& e) {
      throw error(j.planner, " at ", j.speed, " m/s: ", e.what());
    }
  };
  try {
    parallel_for(static_cast<int>(todo.size()), threads, fly, report);
  } catch (const std::exception& e) {
    throw error("evaluation failed: ", e.what());
  }
  report();
  return records;
}

}  // namespace saga::bench
