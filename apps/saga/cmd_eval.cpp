// saga eval: the closed-loop benchmark; saga eval merge: join shards.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <tuple>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saga/bench/evaluation.hpp"
#include "saga/bench/figures.hpp"
#include "saga/bench/replay.hpp"
#include "saga/core/error.hpp"
#include "saga/core/parallel.hpp"
#include "saga/core/text.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "saga/plan/stack/planner_registry.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/map_io.hpp"

namespace saga::cli {

namespace {

struct EvalArgs {
#ifdef SAGA_WITH_TORCH
  std::string planners = "saga,saga-noppe,yopo";
#else
  std::string planners = "ego-planner,fast-planner";  // a build without LibTorch flies no network
#endif
  std::string speeds = "2,3,4";
  int episodes = 50;
  std::uint64_t seed = 1000;
  std::string out;
  std::string models_dir;  // "": plan::find_models_dir's
  std::string shard = "0/1";
  int threads = 0;
  std::string replay;  // which episodes get a replay page ("" = none)
  bool force = false;  // --force: replace another evaluation's results in --out
  ConfigOptions config;
  std::vector<std::string> merge_inputs;
  std::string merge_out;
  std::string command_line;
};

std::vector<std::string> split_names(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) continue;
    // A name goes into every record, table and page (JSON is UTF-8 text).
    if (!is_printable_utf8(item))
      throw error("--planners: planner ", out.size() + 1, " is not UTF-8 text without control characters");
    out.push_back(item);
  }
  if (out.empty()) throw error("--planners must name at least one planner");
  return out;
}

// Beside the results: the command that made them and the configuration it ran with (every
// --config and --set merged), so that a folder of numbers says how to make it again.
void write_outputs(const std::vector<bench::EpisodeRecord>& records, const std::string& dir, const Config& config,
                   const std::string& command_line) {
  std::filesystem::create_directories(dir);
  write_file_atomically(dir + "/command.txt", command_line + "\n");
  write_file_atomically(dir + "/config.yaml", "# the configuration of: " + command_line + "\n" + config.dump() + "\n");
  std::string jsonl;
  for (const auto& r : records) jsonl += bench::to_json_line(r) + "\n";
  write_file_atomically(dir + "/episodes.jsonl", jsonl);
  write_file_atomically(dir + "/results.csv", bench::results_csv(records));
  write_file_atomically(dir + "/table.md", bench::results_table_markdown(records));
  bench::write_success_rate_png(records, dir + "/success_rate.png");
  bench::write_metric_pngs(records, dir);
  if (records.empty()) return;  // an empty shard: no flight to draw
  std::vector<double> speeds;
  const bench::EpisodeRecord* first = nullptr;  // the figure's map: the lowest episode's, as its record names it
  for (const auto& r : records) {
    if (std::find(speeds.begin(), speeds.end(), r.speed) == speeds.end()) speeds.push_back(r.speed);
    if (!first || r.episode < first->episode) first = &r;
  }
  const int first_episode = first->episode;
  const world::PillarsConfig pillars = world::read_pillars(config.section("pillars"), config.source() + ": pillars");
  const world::MapSpec map = world::generate_pillars(pillars, first->map_seed);
  for (double v : speeds) {
    char name[64];
    std::snprintf(name, sizeof(name), "/trajectories_%g.png", v);
    bench::write_trajectories_png(records, map, v, first_episode, dir + name);
  }
}

// A file name from a planner's name: letters, digits and "-_.+" kept, anything else "_".
std::string file_safe(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || std::strchr("-_.+", c) ? c : '_';
  return out;
}

// The chosen episodes flown again, each with the recorder on its plans, into OUT/replays/ (one
// page each and index.html). The flights are deterministic: a replay that ends otherwise than its
// record says so on its row and on stderr.
void write_replays(const std::vector<bench::EpisodeRecord>& records, const EvalArgs& a, const Config& config,
                   const bench::PlannerFactory& factory) {
  const std::vector<std::size_t> picked = bench::pick_replays(records, a.replay);
  const bench::EpisodeSetup setup(config);
  const std::string dir = a.out + "/replays";
  std::filesystem::create_directories(dir);
  std::vector<bench::ReplayEntry> entries(picked.size());
  bench::ReplayOptions options;
  options.depth_range_m = setup.simulator.config().camera.max_range_m;
  const auto fly = [&](int i, int) {
    const bench::EpisodeRecord& rec = records[picked[static_cast<std::size_t>(i)]];
    bench::ReplayEntry& entry = entries[static_cast<std::size_t>(i)];
    entry.record = rec;
    char name[160];
    std::snprintf(name, sizeof(name), "%s_%gmps_episode%d.html", file_safe(rec.planner).c_str(), rec.speed, rec.episode);
    entry.file = name;
    const auto planner = factory(rec.planner, rec.speed);
    const world::MapSpec map = setup.map(rec.map_seed);
    bench::ReplayRecorder recorder(options);
    const sim::EpisodeResult flight = setup.fly(*planner, rec.speed, map, recorder.observer());
    if (flight.outcome != rec.outcome || std::abs(flight.end_time_s - rec.sim_time_s) > 1e-6)
      entry.mismatch = "the record ends " + sim::to_string(rec.outcome) + " at " + std::to_string(rec.sim_time_s) +
                       " s, the replay " + sim::to_string(flight.outcome) + " at " + std::to_string(flight.end_time_s) + " s";
    bench::ReplayInfo info;
    info.planner = rec.planner;
    info.speed_mps = rec.speed;
    info.map_seed = rec.map_seed;
    info.goal_radius_m = setup.episode().goal_radius_m;
    char title[200];
    std::snprintf(title, sizeof(title), "%s at %g m/s, episode %d (pillar map seed %llu)", rec.planner.c_str(), rec.speed,
                  rec.episode, static_cast<unsigned long long>(rec.map_seed));
    info.title = title;
    bench::write_replay(dir + "/" + entry.file, bench::replay_json(recorder, map, world::GeometricWorld(map), flight, info));
  };
  parallel_for(static_cast<int>(picked.size()), resolve_threads(a.threads), fly, {});
  int mismatches = 0;
  for (const auto& e : entries)
    if (!e.mismatch.empty()) {
      ++mismatches;
      std::fprintf(stderr, "eval: replay of %s: %s\n", e.file.c_str(), e.mismatch.c_str());
    }
  write_file_atomically(dir + "/index.html", bench::replay_gallery_html(records, entries, "saga eval: " + a.out));
  std::printf("%zu replay pages -> %s/index.html%s\n", entries.size(), dir.c_str(),
              mismatches ? " (some replays differ from their records: see stderr)" : "");
}

// The first line where two identities differ, for the refusal.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream x(a), y(b);
  std::string lx, ly;
  while (true) {
    const bool gx = static_cast<bool>(std::getline(x, lx)), gy = static_cast<bool>(std::getline(y, ly));
    if (!gx && !gy) return "";
    if (!gx) lx = "(nothing)";
    if (!gy) ly = "(nothing)";
    if (lx != ly) return "'" + lx + "' against '" + ly + "'";
  }
}

// --out holding another evaluation's finished results (identity.txt differs) is refused unless
// --force; with --force (or with none there, or this one's own) every output an evaluation writes
// is removed first, so that no figure, replay or journal of the other is left beside the new.
void refuse_or_clear_other_results(const EvalArgs& a, const std::string& identity) {
  namespace fs = std::filesystem;
  const std::string done = a.out + "/identity.txt";
  const bool other = fs::exists(done) && read_file(done, "shard identity") != identity;
  if (other && !a.force)
    throw error("saga eval: --out '", a.out, "' holds the results of another evaluation (",
                first_difference(identity, read_file(done, "shard identity")),
                ": this one's against theirs): give another --out, or --force to replace them");
  if (!other) return;
  std::fprintf(stderr, "eval: --force: the other evaluation's results in %s removed\n", a.out.c_str());
  for (const auto& entry : fs::directory_iterator(a.out)) {
    const std::string name = entry.path().filename().string();
    const bool output = name == "identity.txt" || name == "episodes.jsonl" || name == "episodes.partial.jsonl" ||
                        name == "results.csv" || name == "table.md" || name == "command.txt" ||
                        name == "config.yaml" || name == "replays" ||
                        (entry.path().extension() == ".png" && entry.is_regular_file());
    if (output) fs::remove_all(entry.path());
  }
}

// A list given on the command line once each: "--speeds 2,2" would fly every map twice.
template <typename T>
std::vector<T> unique_list(const std::vector<T>& values, const char* option) {
  for (size_t i = 0; i < values.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (values[i] == values[j]) {
        std::ostringstream v;
        v << values[i];
        throw error(option, " names '", v.str(), "' twice (each once)");
      }
  return values;
}

// --shard I/N: two whole numbers, 0 <= I < N, nothing else.
void parse_shard(const std::string& text, int& index, int& count) {
  const auto slash = text.find('/');
  const auto whole = [](const std::string& s) {
    return !s.empty() && s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
  };
  if (slash == std::string::npos || !whole(text.substr(0, slash)) || !whole(text.substr(slash + 1)))
    throw error("--shard must look like I/N (two whole numbers, 0 <= I < N), got '", text, "'");
  index = std::stoi(text.substr(0, slash));
  count = std::stoi(text.substr(slash + 1));
  if (count < 1 || index >= count) throw error("--shard I/N needs 0 <= I < N, got '", text, "'");
}

void run_eval(const EvalArgs& a) {
  if (a.out.empty()) throw error("saga eval: --out DIR is required");
  if (!a.replay.empty()) {
    bench::validate_replay_spec(a.replay);
    if (!bench::replay_available()) bench::replay_html("");  // says why, before any flight
  }
  const Config config = load_config(a.config);
  bench::EvalConfig c;
  c.planners = split_names(a.planners);
  c.speeds = parse_numbers(a.speeds, "--speeds", 1, 100);
  c.episodes = a.episodes;
  c.seed = a.seed;
  c.threads = a.threads;
  c.planners = unique_list(c.planners, "--planners");
  c.speeds = unique_list(c.speeds, "--speeds");
  parse_shard(a.shard, c.shard_index, c.shard_count);
  // Every planner by its name's grammar (saga/plan/stack/flight_stack.hpp), with the terminal phase of
  // section `arrival`.
  plan::FlightStackConfig stack = plan::read_flight_stack_config(config, a.models_dir);
  if (stack.guide.fence_inset_m >= 0) {
    // Every pillar map has the bounds of section pillars: the guide's route keeps inside the
    // region a flight must not leave (guide.fence_inset_m).
    const bench::EpisodeSetup setup(config);
    stack.guide.fence_to_region(sim::flight_region(setup.map(c.seed), setup.episode()));
  }
  const auto factory = [&stack](const std::string& name, double speed) {
    return plan::make_flight_planner(name, stack, speed);
  };
  // Fail early on a missing model, before any worker starts.
  for (const auto& n : c.planners) factory(n, c.speeds.front());
  // Resumable: each episode is journalled as it ends; the same command run again after an
  // interruption flies only the episodes the journal lacks. --threads and --out are left out of
  // the identity (they do not change a flight).
  std::filesystem::create_directories(a.out);
  c.journal_path = a.out + "/episodes.partial.jsonl";
  c.journal_identity = "planners=" + a.planners + " speeds=" + a.speeds + " episodes=" + std::to_string(a.episodes) +
                       " seed=" + std::to_string(a.seed) + " shard=" + a.shard + " models-dir=" + stack.models_dir +
                       "\n" + config.dump();
  // What saga eval merge checks every shard against (all but the shard's own index).
  const std::string identity = "shard=" + a.shard + "\nplanners=" + a.planners + "\nspeeds=" + a.speeds +
                               "\nepisodes=" + std::to_string(a.episodes) + "\nseed=" + std::to_string(a.seed) +
                               "\nmodels-dir=" + stack.models_dir + "\n" + config.dump() + "\n";
  // With --replay, the same benchmark finished in this folder before: its episodes are taken and
  // only the replays flown (without --replay the same command flies the benchmark again, as a
  // rebuilt binary's user expects).
  std::vector<bench::EpisodeRecord> records;
  const std::string done_identity = a.out + "/identity.txt", done_episodes = a.out + "/episodes.jsonl";
  refuse_or_clear_other_results(a, identity);
  if (!a.replay.empty() && std::filesystem::exists(done_identity) && std::filesystem::exists(done_episodes) &&
      read_file(done_identity, "shard identity") == identity) {
    std::istringstream in(read_file(done_episodes, "episodes"));
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) records.push_back(bench::from_json_line(line));
    std::fprintf(stderr, "eval: %s holds this benchmark, finished: its %zu episodes are taken, none flown again\n",
                 a.out.c_str(), records.size());
  } else {
    if (std::filesystem::exists(c.journal_path))
      std::fprintf(stderr, "eval: resuming from %s\n", c.journal_path.c_str());
    auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
    records = bench::run_evaluation(c, config, factory, [&last](const bench::EvalProgress& p) {
      if (!progress_due(last, p.done >= p.total)) return;
      const double rate = p.done / std::max(p.elapsed_s, 1e-9);
      std::fprintf(stderr, "\reval: %d/%d episodes  %.1f s  ETA %s   ", p.done, p.total, p.elapsed_s,
                   p.done > 0 ? (std::to_string(static_cast<int>((p.total - p.done) / rate)) + " s").c_str() : "--");
    });
    std::fprintf(stderr, "\n");
  }
  write_outputs(records, a.out, config, a.command_line);
  write_file_atomically(a.out + "/identity.txt", identity);
  std::filesystem::remove(c.journal_path);  // the results are complete
  double sim_s = 0, wall_s = 0;
  for (const auto& r : records) sim_s += r.sim_time_s, wall_s += r.wall_s;
  if (!a.replay.empty()) write_replays(records, a, config, factory);
  std::cout << bench::results_table_markdown(records) << "\n"
            << records.size() << " episodes -> " << a.out << " (episodes.jsonl, results.csv, table.md, figures); "
            << sim_s / std::max(wall_s, 1e-9) << " simulated s per wall s per core\n";
}

// A shard's identity.txt: its "shard=I/N" line and the rest (planners, speeds, episodes, seed,
// models folder, the whole configuration), which every shard of one benchmark shares.
struct ShardIdentity {
  int index = 0, count = 1;
  std::string planners;  // the planners= line
  std::string rest;      // the other lines
};

ShardIdentity read_identity(const std::string& dir) {
  const std::string path = dir + "/identity.txt";
  if (!std::filesystem::exists(path))
    throw error("shard '", dir, "' has no identity.txt (a complete saga eval --out folder has one; this one is "
                "unfinished, or was made before merge checked shards): fly it again with saga eval --shard");
  const std::string text = read_file(path, "shard identity");
  ShardIdentity id;
  const auto nl = text.find('\n');
  if (nl == std::string::npos || std::sscanf(text.c_str(), "shard=%d/%d", &id.index, &id.count) != 2)
    throw error("'", path, "' does not begin with a shard=I/N line");
  // The planners line apart: planner sets flown apart on the same maps join (run_merge).
  std::istringstream lines(text.substr(nl + 1));
  for (std::string line; std::getline(lines, line);) {
    if (id.planners.empty() && line.rfind("planners=", 0) == 0) {
      id.planners = line;
    } else {
      id.rest += line + "\n";
    }
  }
  return id;
}

// The value of `key=` in an identity's lines ("" when absent).
std::string identity_value(const std::string& lines, const std::string& key) {
  std::istringstream in(lines);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  return "";
}

// A record is what its shard's identity says it flew: one of its planners, one of its speeds, an
// episode of its share (episode % N == I, below --episodes) on the map of seed + episode. An
// edited record (a planner renamed, a map seed changed) is refused by name.
void check_record(const bench::EpisodeRecord& r, const ShardIdentity& id, const std::string& where) {
  const auto planners = split_names(id.planners.substr(id.planners.find('=') + 1));
  const auto speeds = parse_numbers(identity_value(id.rest, "speeds"), "the shard's speeds", 1, 100);
  const std::string episodes_text = identity_value(id.rest, "episodes"), seed_text = identity_value(id.rest, "seed");
  if (episodes_text.empty() || seed_text.empty()) throw error(where, ": the shard's identity.txt names no episodes or seed");
  const long long episodes = std::stoll(episodes_text);
  const std::uint64_t seed = std::stoull(seed_text);
  if (std::find(planners.begin(), planners.end(), r.planner) == planners.end())
    throw error(where, ": planner '", r.planner, "' is not one the shard flew (", id.planners, ")");
  if (std::find(speeds.begin(), speeds.end(), r.speed) == speeds.end())
    throw error(where, ": speed ", r.speed, " m/s is not one the shard flew");
  if (r.episode < 0 || r.episode >= episodes || r.episode % id.count != id.index)
    throw error(where, ": episode ", r.episode, " is not one of shard ", id.index, "/", id.count, "'s ", episodes);
  if (r.map_seed != seed + static_cast<std::uint64_t>(r.episode))
    throw error(where, ": episode ", r.episode, " names map seed ", r.map_seed, ", but the shard flies seed ", seed,
                " + episode = ", seed + static_cast<std::uint64_t>(r.episode));
}

void run_merge(const EvalArgs& a) {
  if (a.merge_out.empty() || a.merge_inputs.empty()) throw error("saga eval merge: give --out DIR and shard folders");
  // Every shard of the same benchmark (speeds, maps, seeds, models, configuration). Shards of one
  // planner set: each index once. Planner sets flown apart on those maps join; a planner in two
  // of them is refused below, by its episodes.
  const ShardIdentity first = read_identity(a.merge_inputs.front());
  std::vector<std::pair<std::string, int>> indices;  // (planners, index)
  std::vector<std::pair<std::string, int>> counts;   // (planners, shard count)
  for (const auto& dir : a.merge_inputs) {
    const ShardIdentity id = read_identity(dir);
    if (id.rest != first.rest)
      throw error("shard '", dir, "' is of another benchmark than '", a.merge_inputs.front(), "': ",
                  first_difference(id.rest, first.rest), " (speeds, episodes, seed, models and "
                  "configuration must be the same in every shard)");
    for (const auto& [planners, count] : counts)
      if (planners == id.planners && count != id.count)
        throw error("shard '", dir, "' is one of ", id.count, " shards, another of its planners one of ", count);
    if (std::find(indices.begin(), indices.end(), std::make_pair(id.planners, id.index)) != indices.end())
      throw error("shard ", id.index, "/", id.count, " is given twice ('", dir, "')");
    indices.emplace_back(id.planners, id.index);
    if (std::none_of(counts.begin(), counts.end(), [&](const auto& c) { return c.first == id.planners; }))
      counts.emplace_back(id.planners, id.count);
  }
  for (const auto& entry : counts) {
    const std::string& planners = entry.first;
    const int count = entry.second;
    const auto given = std::count_if(indices.begin(), indices.end(), [&](const auto& i) { return i.first == planners; });
    if (given != count)
      std::fprintf(stderr, "eval merge: %d of %d shards of %s given: the results cover only their episodes\n",
                   static_cast<int>(given), count, planners.c_str());
  }
  std::vector<bench::EpisodeRecord> records;
  for (const auto& dir : a.merge_inputs) {
    const ShardIdentity id = read_identity(dir);
    std::istringstream in(read_file(dir + "/episodes.jsonl", "shard episodes"));
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      if (line.empty()) continue;
      records.push_back(bench::from_json_line(line));
      check_record(records.back(), id, dir + "/episodes.jsonl line " + std::to_string(line_no));
    }
  }
  std::sort(records.begin(), records.end(), [](const auto& x, const auto& y) {
    return std::tie(x.episode, x.speed, x.planner) < std::tie(y.episode, y.speed, y.planner);
  });
  for (size_t k = 1; k < records.size(); ++k)
    if (records[k].episode == records[k - 1].episode && records[k].speed == records[k - 1].speed &&
        records[k].planner == records[k - 1].planner)
      throw error("episode ", records[k].episode, " of ", records[k].planner, " at ", records[k].speed,
                  " m/s appears in two shards");
  write_outputs(records, a.merge_out, load_config(a.config), a.command_line);
  std::cout << bench::results_table_markdown(records) << "\n" << records.size() << " episodes merged -> " << a.merge_out << "\n";
}

// --planners' help: the grammar and every base planner this build knows (the registry's).
std::string planners_help() {
  std::string h = "comma-separated planner names, BASE[+oracle][+guide][+check]. BASE:";
  for (const plan::PlannerEntry& e : plan::builtin_planners().entries())
    h += "\n  " + (e.name.empty() ? std::string("NAME | FILE.pt") : e.name.back() == ':' ? e.name + "FILE" : e.name) +
         ": " + e.summary;
  h += "\n+oracle: the candidates ranked by the training cost on the true map; +guide: steered along a route over "
       "the map it fuses (section guide); +check: choosing by the depth check (section check)";
  return h;
}

}  // namespace

void register_eval(CLI::App& app, int argc, char** argv) {
  auto a = std::make_shared<EvalArgs>();
  a->command_line = joined_command_line(argc, argv);
  auto* cmd = app.add_subcommand("eval", "closed-loop benchmark: planners x speeds x seeded pillar maps");
  cmd->add_option("--planners", a->planners, planners_help())->capture_default_str();
  cmd->add_option("--speeds", a->speeds, "maximum speeds (m/s)")->capture_default_str();
  cmd->add_option("--episodes", a->episodes, "maps per speed (the same for every planner)")->capture_default_str()->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", a->seed, "episode e flies the map of seed + e")->capture_default_str()->check(seed_check());
  cmd->add_option("--out", a->out, "output folder");
  cmd->add_option("--models-dir", a->models_dir,
                  "folder of the model files (default: $SAGA_MODELS_DIR, else ./models, else the models saga was built or installed with)");
  cmd->add_option("--shard", a->shard, "I/N: run every N-th episode starting at I")->capture_default_str();
  cmd->add_option("--threads", a->threads, "parallel episodes (0 = all cores)")->capture_default_str()->check(CLI::Range(0, 1024));
  cmd->add_flag("--force", a->force, "replace the results of another evaluation (another planners, speeds, seed or configuration) in --out");
  cmd->add_option("--replay", a->replay, "also write 3D replay pages into OUT/replays (index.html links them): failures, all, or episode numbers 3,7,12");
  add_config_options(*cmd, a->config);
  auto* merge = cmd->add_subcommand("merge", "join the episodes of several shards and write the results");
  merge->add_option("--out", a->merge_out, "output folder")->required();
  merge->add_option("shards", a->merge_inputs, "shard output folders")->required();
  add_config_options(*merge, a->config);
  merge->callback([a]() { run_merge(*a); });
  cmd->callback([a, merge]() {
    if (!merge->parsed()) run_eval(*a);
  });
}

}  // namespace saga::cli
