// The episode record's JSONL line (the journal of saga eval and episodes.jsonl).
#include "saga/bench/episode_record.hpp"

#include <cmath>
#include <regex>

#include <nlohmann/json.hpp>

#include "saga/core/error.hpp"

namespace saga::bench {

namespace {

// JSON has no NaN or inf: non-finite numbers are written as null and read back as NaN.
nlohmann::ordered_json number(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); }

double number_at(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw error("episode record lacks '", key, "'");
  if (it->is_null()) return std::nan("");
  if (!it->is_number()) throw error("episode record: '", key, "' is ", it->dump(), ", not a number");
  return it->get<double>();
}

// A non-negative integer field up to `hi`. nlohmann converts a float or a negative number to an
// unsigned type unchecked (undefined behaviour, found by fuzz_episodes): only JSON's unsigned
// integers are taken.
std::uint64_t count_at(const nlohmann::json& j, const char* key, std::uint64_t hi) {
  const auto it = j.find(key);
  if (it == j.end()) throw error("episode record lacks '", key, "'");
  if (!it->is_number_unsigned() || it->get<std::uint64_t>() > hi)
    throw error("episode record: '", key, "' is ", it->dump(), ", not an integer in [0, ", hi, "]");
  return it->get<std::uint64_t>();
}

}  // namespace

std::string to_json_line(const EpisodeRecord& r) {
  nlohmann::ordered_json j;
  j["planner"] = r.planner;
  j["speed"] = number(r.speed);
  j["episode"] = r.episode;
  j["map_seed"] = r.map_seed;
  j["outcome"] = sim::to_string(r.outcome);
  j["time_s"] = number(r.metrics.time_s);
  j["length_m"] = number(r.metrics.length_m);
  j["avg_safety_m"] = number(r.metrics.avg_clearance_m);
  j["min_safety_m"] = number(r.metrics.min_clearance_m);
  j["smoothness"] = number(r.metrics.smoothness);
  j["latency_ms"] = number(r.metrics.mean_latency_ms);
  j["max_speed_mps"] = number(r.metrics.max_speed_mps);
  j["anchor_switch_rate"] = number(r.metrics.anchor_switch_rate);
  j["plans"] = r.plans;
  j["measured_starts"] = r.measured_starts;
  j["dropped_frames"] = r.dropped_frames;
  j["stalls"] = r.stalls;
  j["sim_time_s"] = number(r.sim_time_s);
  j["wall_s"] = number(r.wall_s);
  nlohmann::ordered_json path = nlohmann::ordered_json::array();
  for (const Vec3& p : r.path) path.push_back({number(p.x()), number(p.y()), number(p.z())});
  j["path"] = path;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);  // a name's bytes that are not UTF-8: U+FFFD
}

EpisodeRecord from_json_line(const std::string& line) {
  // Records of the first format print non-finite numbers bare (inf, -inf, nan): read as null.
  static const std::regex bare_non_finite(R"((:\s*|\[\s*|,\s*)-?(inf|nan)\b)");
  nlohmann::json j = nlohmann::json::parse(std::regex_replace(line, bare_non_finite, "$1null"), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw error("episode record is not a JSON object: ", line.substr(0, 80));
  try {
    EpisodeRecord r;
    r.planner = j.at("planner").get<std::string>();
    r.speed = number_at(j, "speed");
    r.episode = static_cast<int>(count_at(j, "episode", 1000000));
    r.map_seed = count_at(j, "map_seed", UINT64_MAX);
    const std::string o = j.at("outcome").get<std::string>();
    bool known = false;
    for (auto oc : {sim::EpisodeOutcome::kSuccess, sim::EpisodeOutcome::kCollision, sim::EpisodeOutcome::kTimeout,
                    sim::EpisodeOutcome::kLeftMap, sim::EpisodeOutcome::kPlannerError})
      if (sim::to_string(oc) == o) r.outcome = oc, known = true;
    if (!known) throw error("episode record: unknown outcome '", o, "'");
    r.metrics.time_s = number_at(j, "time_s");
    r.metrics.length_m = number_at(j, "length_m");
    r.metrics.avg_clearance_m = number_at(j, "avg_safety_m");
    r.metrics.min_clearance_m = number_at(j, "min_safety_m");
    r.metrics.smoothness = number_at(j, "smoothness");
    r.metrics.mean_latency_ms = number_at(j, "latency_ms");
    r.metrics.max_speed_mps = number_at(j, "max_speed_mps");
    // Added later: records written before it read as NaN.
    r.metrics.anchor_switch_rate = j.contains("anchor_switch_rate") ? number_at(j, "anchor_switch_rate") : std::nan("");
    r.plans = static_cast<int>(count_at(j, "plans", INT32_MAX));
    // Added later: records written before it started every plan from the reference.
    r.measured_starts = j.contains("measured_starts") ? static_cast<int>(count_at(j, "measured_starts", r.plans)) : 0;
    // Added later still: records written before it dropped no frame.
    r.dropped_frames = j.contains("dropped_frames") ? static_cast<int>(count_at(j, "dropped_frames", INT32_MAX)) : 0;
    // Added with the guide: records written before it had none.
    r.stalls = j.contains("stalls") ? static_cast<int>(count_at(j, "stalls", r.plans)) : 0;
    r.sim_time_s = number_at(j, "sim_time_s");
    r.wall_s = number_at(j, "wall_s");
    for (const auto& p : j.at("path")) {
      if (!p.is_array() || p.size() != 3) throw error("episode record: a path point is ", p.dump(), ", not [x, y, z]");
      r.path.emplace_back(p[0].is_null() ? std::nan("") : p[0].get<double>(), p[1].is_null() ? std::nan("") : p[1].get<double>(),
                          p[2].is_null() ? std::nan("") : p[2].get<double>());
    }
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw error("episode record: ", e.what(), " in ", line.substr(0, 80));
  }
}

}  // namespace saga::bench
