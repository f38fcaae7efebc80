#include "saga/bench/evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <tuple>
#include <thread>

#include <nlohmann/json.hpp>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/core/parallel.hpp"
#include "saga/plan/stack/flight_stack.hpp"
#include "saga/world/generators.hpp"

namespace saga::bench {

namespace {

// The journal of a resumable evaluation: a header line naming the run, then one record a line.
// Records are round-trip exact (nlohmann-json prints the shortest exact double), so a resumed
// run ends with the same results as an uninterrupted one.
class Journal {
 public:
  Journal(const std::string& path, const std::string& identity) : path_(path) {
    const nlohmann::json header = {{"saga_eval_journal", 1}, {"identity", identity}};
    std::string kept = header.dump() + "\n";
    if (std::filesystem::exists(path)) {
      std::istringstream in(read_file(path, "evaluation journal"));
      std::string line;
      std::getline(in, line);
      const nlohmann::json found = nlohmann::json::parse(line, nullptr, false);
      if (found.is_discarded() || !found.is_object() || found.value("identity", "") != identity)
        throw error("'", path, "' is the journal of another evaluation (other planners, speeds, episodes, seed, ",
                    "shard or configuration): remove it, or give the same command, or choose another --out");
      std::vector<std::string> lines;
      for (; std::getline(in, line);) lines.push_back(line);
      for (size_t i = 0; i < lines.size(); ++i) {
        try {
          records_.push_back(from_json_line(lines[i]));
          kept += lines[i] + "\n";
        } catch (const Error& e) {
          // Only the last line can be torn (the run was killed while writing it).
          if (i + 1 != lines.size()) throw error("'", path, "' line ", i + 2, ": ", e.what());
        }
      }
    }
    write_file_atomically(path, kept);  // the torn line dropped before anything is appended
    file_ = std::fopen(path.c_str(), "ab");
    if (!file_) throw error("cannot append to the evaluation journal '", path, "'");
  }
  ~Journal() {
    if (file_) std::fclose(file_);
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const std::vector<EpisodeRecord>& records() const { return records_; }

  void append(const EpisodeRecord& r) {
    const std::string line = to_json_line(r) + "\n";
    std::lock_guard<std::mutex> lock(mutex_);
    if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
      throw error("cannot append to the evaluation journal '", path_, "' (disk full?)");
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
  std::vector<EpisodeRecord> records_;
};

}  // namespace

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
  const sim::EpisodeConfig base = sim::read_episode_config(sim_config);
  for (double v : c.speeds) {  // every speed refused by name before any flight starts
    sim::EpisodeConfig at = base;
    at.max_speed_mps = v;
    at.validate();
  }
  const world::CameraConfig camera = world::read_camera(sim_config);
  const sim::QuadrotorParams vehicle = sim::read_quadrotor_params(sim_config);
  const sim::ControllerGains gains = sim::read_controller_gains(sim_config);
  const world::PillarsConfig pillars = world::read_pillars(sim_config.section("pillars"), sim_config.source() + ": pillars");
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
      const world::GeometricWorld world(world::generate_pillars(pillars, r.map_seed));
      sim::EpisodeConfig ec = base;
      ec.max_speed_mps = j.speed;
      const sim::EpisodeResult res = sim::run_episode(world, *planner, ec, camera, vehicle, gains);
      r.outcome = res.outcome;
      r.metrics = res.metrics;
      r.sim_time_s = res.end_time_s;
      r.plans = res.plans;
      r.measured_starts = res.measured_starts;
      r.dropped_frames = res.dropped_frames;
      const int stride = std::max(1, static_cast<int>(std::lround(ec.control_rate_hz / 5.0)));
      for (size_t i = 0; i < res.trace.size(); i += static_cast<size_t>(stride)) r.path.push_back(res.trace[i].position);
      r.path.push_back(res.trace.back().position);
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

namespace {

// A number for the CSV and the table: 10 significant digits.
std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// A metric with no value (averaged over no successful flight) is an empty CSV field, never "nan"
// (found by the soak).
std::string csv_num(double v) { return std::isfinite(v) ? num(v) : std::string(); }

struct Aggregate {
  int episodes = 0, successes = 0;
  double time = 0, length = 0, avg_safety = 0, min_safety = 0, smoothness = 0, latency = 0;
};

std::map<std::pair<double, std::string>, Aggregate> aggregate(const std::vector<EpisodeRecord>& records) {
  std::map<std::pair<double, std::string>, Aggregate> m;
  for (const auto& r : records) {
    Aggregate& a = m[{r.speed, r.planner}];
    ++a.episodes;
    a.latency += r.metrics.mean_latency_ms;
    if (r.outcome != sim::EpisodeOutcome::kSuccess) continue;
    ++a.successes;
    a.time += r.metrics.time_s;
    a.length += r.metrics.length_m;
    a.avg_safety += r.metrics.avg_clearance_m;
    a.min_safety += r.metrics.min_clearance_m;
    a.smoothness += r.metrics.smoothness;
  }
  for (auto& [k, a] : m) {
    const double s = a.successes > 0 ? 1.0 / a.successes : std::nan("");
    a.time *= s, a.length *= s, a.avg_safety *= s, a.min_safety *= s, a.smoothness *= s;
    a.latency /= std::max(1, a.episodes);
  }
  return m;
}

// The paper's selection first, in the paper's columns (SAGA, SAGA w/o PPE, YOPO, Ego-planner,
// Fast-planner), then the +oracle and then the +check variants in the same order; other
// planners after those of their group, as they first appear.
std::vector<std::string> planner_order(const std::vector<EpisodeRecord>& records) {
  std::vector<std::string> names;
  for (const auto& r : records)
    if (std::find(names.begin(), names.end(), r.planner) == names.end()) names.push_back(r.planner);
  static const std::vector<std::string> paper{"saga", "saga-noppe", "yopo", "ego-planner", "fast-planner"};
  const auto rank = [](const std::string& name) {
    plan::PlannerSpec spec;
    try {
      spec = plan::PlannerSpec::parse(name);
    } catch (const Error&) {  // a name no planner has (a foreign record): last, as it came
      return std::pair<int, int>(3, static_cast<int>(paper.size()));
    }
    const auto at = std::find(paper.begin(), paper.end(), spec.base);
    return std::pair<int, int>(spec.check ? 2 : spec.oracle ? 1 : 0, static_cast<int>(at - paper.begin()));
  };
  std::stable_sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  return names;
}

}  // namespace

std::string results_csv(const std::vector<EpisodeRecord>& records) {
  std::ostringstream os;
  os << "speed_mps,planner,episodes,successes,success_rate,time_s,length_m,avg_safety_m,min_safety_m,smoothness,"
        "latency_ms\n";
  for (const auto& [key, a] : aggregate(records)) {
    os << num(key.first) << "," << key.second << "," << a.episodes << "," << a.successes << ","
       << csv_num(static_cast<double>(a.successes) / a.episodes) << "," << csv_num(a.time) << "," << csv_num(a.length)
       << "," << csv_num(a.avg_safety) << "," << csv_num(a.min_safety) << "," << csv_num(a.smoothness) << ","
       << csv_num(a.latency) << "\n";
  }
  return os.str();
}

std::string results_table_markdown(const std::vector<EpisodeRecord>& records) {
  const auto agg = aggregate(records);
  const auto names = planner_order(records);
  std::vector<double> speeds;
  for (const auto& [k, a] : agg)
    if (std::find(speeds.begin(), speeds.end(), k.first) == speeds.end()) speeds.push_back(k.first);
  struct Row {
    const char* label;
    bool higher_better;
    std::function<double(const Aggregate&)> value;
    bool percent;
  };
  const std::vector<Row> rows = {
      {"Time Consumption (s) ↓", false, [](const Aggregate& a) { return a.time; }, false},
      {"Traj. Length (m) ↓", false, [](const Aggregate& a) { return a.length; }, false},
      {"Avg. Safety (m) ↑", true, [](const Aggregate& a) { return a.avg_safety; }, false},
      {"Min. Safety (m) ↑", true, [](const Aggregate& a) { return a.min_safety; }, false},
      {"Smoothness (m²/s⁵) ↓", false, [](const Aggregate& a) { return a.smoothness; }, false},
      {"Planning latency (ms) ↓", false, [](const Aggregate& a) { return a.latency; }, false},
      {"Success Rate ↑", true, [](const Aggregate& a) { return static_cast<double>(a.successes) / a.episodes; }, true},
  };
  std::ostringstream os;
  if (records.empty()) return "No episodes (an empty shard).\n";
  os << "| Velocity | Metric |";
  for (const auto& n : names) os << " " << n << " |";
  os << "\n|---|---|";
  for (size_t i = 0; i < names.size(); ++i) os << "---:|";
  os << "\n";
  for (double v : speeds) {
    for (size_t ri = 0; ri < rows.size(); ++ri) {
      const Row& row = rows[ri];
      std::vector<double> vals;
      for (const auto& n : names) {
        const auto it = agg.find({v, n});
        vals.push_back(it == agg.end() ? std::nan("") : row.value(it->second));
      }
      double best = std::nan("");
      for (double x : vals)
        if (std::isfinite(x) && (!std::isfinite(best) || (row.higher_better ? x > best : x < best))) best = x;
      os << "| " << (ri == 0 ? num(v) + " m/s" : "") << " | " << row.label << " |";
      for (double x : vals) {
        char buf[64];
        if (!std::isfinite(x)) {
          std::snprintf(buf, sizeof(buf), "–");
        } else if (row.percent) {
          std::snprintf(buf, sizeof(buf), "%.2f%%", 100.0 * x);
        } else {
          std::snprintf(buf, sizeof(buf), "%.4f", x);
        }
        const bool bold = std::isfinite(x) && x == best && names.size() > 1;
        os << " " << (bold ? "**" : "") << buf << (bold ? "**" : "") << " |";
      }
      os << "\n";
    }
  }
  os << "\nSuccess Rate over all flights, the other rows over the successful ones (best in bold). Avg. and "
        "Min. Safety are the distances to the nearest obstacle other than the ground (collisions count the "
        "ground). A plain planner name flies the paper's selection (the lowest predicted score as it is); "
        "NAME+check chooses through this project's depth check.\n";
  // A planner that failed (NaN or inf out of a network) is not a timeout: say where it happened.
  std::map<std::pair<std::string, double>, int> errors;
  for (const auto& r : records)
    if (r.outcome == sim::EpisodeOutcome::kPlannerError) ++errors[{r.planner, r.speed}];
  for (const auto& [key, n] : errors)
    os << "\n**Planner errors**: " << key.first << " at " << num(key.second) << " m/s failed in " << n
       << " episode(s) (outcome planner_error: the planner's output was not finite).\n";
  return os.str();
}

}  // namespace saga::bench
