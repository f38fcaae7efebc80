// The replay page: what a flight's plans were, recorded as it flies, and the page written from
// the template the build made from web/ (replay_page.cpp).
#include "saga/bench/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <type_traits>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "saga/core/error.hpp"
#include "saga/bench/tables.hpp"
#include "saga/core/file_io.hpp"

namespace saga::bench {

namespace detail {
// The page template of this build (replay_page.cpp): its text, or an empty view without one.
std::string_view replay_template();
}  // namespace detail

namespace {

using Json = nlohmann::ordered_json;

constexpr plan::PlanSource kSources[] = {plan::PlanSource::kLattice, plan::PlanSource::kArrival, plan::PlanSource::kKeep,
                                         plan::PlanSource::kEscape,  plan::PlanSource::kBrake,   plan::PlanSource::kSpline};

std::uint8_t source_code(plan::PlanSource s) {
  for (std::size_t i = 0; i < std::size(kSources); ++i)
    if (kSources[i] == s) return static_cast<std::uint8_t>(i);
  throw error("replay: a plan source without a name");
}

std::string base64(const void* data, std::size_t size) {
  static const char* const alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* b = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const unsigned v = (b[i] << 16) | (i + 1 < size ? b[i + 1] << 8 : 0) | (i + 2 < size ? b[i + 2] : 0);
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += i + 1 < size ? alphabet[(v >> 6) & 63] : '=';
    out += i + 2 < size ? alphabet[v & 63] : '=';
  }
  return out;
}

// A typed array as the page decodes it (little-endian, as on every machine saga builds for).
template <typename T>
std::string packed(const std::vector<T>& v) {
  static_assert(std::is_arithmetic_v<T>);
  return base64(v.data(), v.size() * sizeof(T));
}

Json xyz(const Vec3& p) { return Json::array({p.x(), p.y(), p.z()}); }

// A JSON number, or null where it is not finite.
Json number(double v) { return std::isfinite(v) ? Json(v) : Json(); }

Json obstacle_json(const world::Obstacle& o) {
  return std::visit(
      [](const auto& x) -> Json {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, world::Cylinder>) {
          return {{"type", "cylinder"}, {"base", xyz(x.base)}, {"top", xyz(x.top)}, {"radius", x.radius}};
        } else if constexpr (std::is_same_v<T, world::Box>) {
          return {{"type", "box"}, {"center", xyz(x.center)}, {"half", xyz(x.half_extent)}, {"yaw", x.yaw_rad}};
        } else {
          return {{"type", "ring"},       {"center", xyz(x.center)},   {"yaw", x.yaw_rad},
                  {"semi_h", x.semi_axis_h}, {"semi_v", x.semi_axis_v}, {"tube", x.tube_radius}};
        }
      },
      o);
}

// The frame at 1/k of its size, each pixel the nearest surface of its block (a thin pillar stays
// visible), as 8-bit grey: white at 0 m, black at `range` and where nothing was hit.
std::vector<std::uint8_t> depth_png(const world::DepthImage& d, int k, double range) {
  const int w = std::max(1, d.width / k), h = std::max(1, d.height / k);
  cv::Mat img(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      float z = world::DepthImage::kNoHit;
      for (int dv = 0; dv < k; ++dv)
        for (int du = 0; du < k; ++du) {
          const int uu = u * k + du, vv = v * k + dv;
          if (uu < d.width && vv < d.height) z = std::min(z, d.at(uu, vv));
        }
      const double x = world::DepthImage::is_hit(z) ? std::clamp(1.0 - z / range, 0.0, 1.0) : 0.0;
      img.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(std::lround(255.0 * x));
    }
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", img, png)) throw error("replay: OpenCV could not encode a depth frame as PNG");
  return png;
}

}  // namespace

void ReplayOptions::validate() const {
  if (points_per_candidate < 2 || points_per_candidate > 100)
    throw error("replay: points_per_candidate ", points_per_candidate, " is out of range [2, 100]");
  if (depth_downsample < 1 || depth_downsample > 16)
    throw error("replay: depth_downsample ", depth_downsample, " is out of range [1, 16]");
  if (!std::isfinite(depth_range_m) || depth_range_m <= 0 || depth_range_m > 1000)
    throw error("replay: depth_range_m ", depth_range_m, " is out of range (0, 1000] m");
  if (max_depth_bytes > (std::size_t{1} << 30))
    throw error("replay: max_depth_bytes ", max_depth_bytes, " is above 1 GiB");
}

ReplayRecorder::ReplayRecorder(ReplayOptions options) : options_(options) { options_.validate(); }

sim::PlanObserver ReplayRecorder::observer() {
  return [this](const sim::PlanEvent& e) {
    const plan::PlanResult& r = e.result;
    ReplayPlan p;
    p.time_s = e.time_s;
    p.chosen = r.chosen;
    p.source = r.best().source;
    const int S = options_.points_per_candidate;
    for (const plan::Candidate& c : r.candidates) {
      p.candidate_source.push_back(c.source);
      p.candidate_anchor.push_back(c.anchor);
      p.score.push_back(static_cast<float>(c.score));
      const double T = c.trajectory.duration();
      for (int k = 0; k < S; ++k) p.points.push_back(e.origin + e.R_wb * c.trajectory.position(T * k / (S - 1)));
    }
    if (options_.max_depth_bytes > 0 && e.depth.width > 0)
      p.depth_png = depth_png(e.depth, options_.depth_downsample, options_.depth_range_m);
    plans_.push_back(std::move(p));
  };
}

std::string replay_json(const ReplayRecorder& recorder, const world::MapSpec& map, const world::World& world,
                        const sim::EpisodeResult& flight, const ReplayInfo& info) {
  if (flight.trace.empty()) throw error("replay: the flight has no trace");
  const ReplayOptions& opt = recorder.options();
  Json j;
  j["version"] = 1;
  j["title"] = info.title;
  j["planner"] = info.planner;
  j["speed"] = info.speed_mps;
  j["map_seed"] = info.map_seed;
  j["outcome"] = sim::to_string(flight.outcome);
  j["end_time_s"] = flight.end_time_s;
  const sim::FlightMetrics& m = flight.metrics;
  j["metrics"] = {{"time_s", number(m.time_s)},           {"length_m", number(m.length_m)},
                  {"avg_safety_m", number(m.avg_clearance_m)}, {"min_safety_m", number(m.min_clearance_m)},
                  {"max_speed_mps", number(m.max_speed_mps)},  {"mean_latency_ms", number(m.mean_latency_ms)},
                  {"plans", flight.plans}};
  Json obstacles = Json::array();
  for (const auto& o : map.obstacles) obstacles.push_back(obstacle_json(o));
  j["map"] = {{"generator", map.generator},
              {"bounds", {{"min", xyz(map.bounds.min)}, {"max", xyz(map.bounds.max)}}},
              {"start", xyz(map.start)},
              {"goal", xyz(map.goal)},
              {"goal_radius", info.goal_radius_m},
              {"ground", map.ground},
              {"obstacles", obstacles}};

  std::vector<float> t, p, speed, clearance;
  for (const sim::TracePoint& tp : flight.trace) {
    t.push_back(static_cast<float>(tp.t));
    for (int a = 0; a < 3; ++a) p.push_back(static_cast<float>(tp.position[a]));
    speed.push_back(static_cast<float>(tp.velocity.norm()));
    clearance.push_back(static_cast<float>(world.obstacle_distance(tp.position)));
  }
  j["path"] = {{"t", packed(t)}, {"p", packed(p)}, {"speed", packed(speed)}, {"clearance", packed(clearance)}};

  const auto& plans = recorder.plans();
  std::vector<float> plan_t, score;
  std::vector<std::int16_t> chosen, points;
  std::vector<std::uint8_t> source, candidate_source;
  std::vector<std::int8_t> anchor;
  std::vector<std::int32_t> offset{0};
  for (const ReplayPlan& rp : plans) {
    plan_t.push_back(static_cast<float>(rp.time_s));
    chosen.push_back(static_cast<std::int16_t>(rp.chosen));
    source.push_back(source_code(rp.source));
    for (std::size_t c = 0; c < rp.score.size(); ++c) {
      candidate_source.push_back(source_code(rp.candidate_source[c]));
      anchor.push_back(static_cast<std::int8_t>(std::clamp(rp.candidate_anchor[c], -1, 127)));
      score.push_back(rp.score[c]);
    }
    offset.push_back(offset.back() + static_cast<std::int32_t>(rp.score.size()));
    // Centimetres, world frame: +-327 m is far beyond any map.
    for (const Vec3& q : rp.points)
      for (int a = 0; a < 3; ++a)
        points.push_back(static_cast<std::int16_t>(std::clamp(std::lround(q[a] * 100.0), -32767L, 32767L)));
  }
  Json names = Json::array();
  for (plan::PlanSource s : kSources) names.push_back(plan::to_string(s));
  j["plans"] = {{"count", plans.size()},
                {"points_per_candidate", opt.points_per_candidate},
                {"source_names", names},
                {"t", packed(plan_t)},
                {"chosen", packed(chosen)},
                {"source", packed(source)},
                {"offset", packed(offset)},
                {"candidate_source", packed(candidate_source)},
                {"candidate_anchor", packed(anchor)},
                {"score", packed(score)},
                {"points", packed(points)}};

  // Every plan's frame if they fit the budget, else every k-th plan's.
  std::size_t total = 0;
  for (const ReplayPlan& rp : plans) total += rp.depth_png.size();
  const std::size_t every = opt.max_depth_bytes == 0 || total == 0
                                ? 0
                                : std::max<std::size_t>(1, (total + opt.max_depth_bytes - 1) / opt.max_depth_bytes);
  Json frames = Json::array();
  for (std::size_t k = 0; every > 0 && k < plans.size(); k += every)
    if (!plans[k].depth_png.empty())
      frames.push_back({{"plan", k}, {"png", base64(plans[k].depth_png.data(), plans[k].depth_png.size())}});
  j["depth"] = {{"range_m", opt.depth_range_m}, {"every", every}, {"frames", frames}};
  j["collision"] = flight.outcome == sim::EpisodeOutcome::kCollision ? xyz(flight.trace.back().position) : Json();
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);  // a name's bytes that are not UTF-8: U+FFFD
}

bool replay_available() { return !detail::replay_template().empty(); }

std::string replay_html(const std::string& json) {
  const std::string_view page = detail::replay_template();
  if (page.empty())
    throw error("this build has no replay page: node and npm were not found when it was configured "
                "(scripts/install_deps.sh installs them; then configure and build again)");
  static constexpr std::string_view kMarker = "__SAGA_REPLAY_DATA__";
  const std::size_t at = page.find(kMarker);
  if (at == std::string_view::npos) throw error("the replay template of this build has no data placeholder");
  // The JSON sits inside a script element, whose text ends at "</script" in any case and whose
  // end "<!--" and "<script" inside it can move: no '<' may appear in it. JSON has '<' only inside
  // strings, where "\u003c" is the same character.
  std::string data;
  data.reserve(json.size());
  for (const char c : json) {
    if (c == '<') data += "\\u003c";
    else data += c;
  }
  std::string out;
  out.reserve(page.size() + data.size());
  out.append(page.substr(0, at)).append(data).append(page.substr(at + kMarker.size()));
  return out;
}

void write_replay(const std::string& path, const std::string& json) {
  const std::string html = replay_html(json);
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (!folder.empty()) std::filesystem::create_directories(folder);
  write_file_atomically(path, html);
}

namespace {

std::string escape_html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}

}  // namespace

std::string replay_gallery_html(const std::vector<EpisodeRecord>& records, const std::vector<ReplayEntry>& replays,
                                const std::string& title) {
  struct Row {
    int episodes = 0, successes = 0;
    double min_safety = 0;
    std::vector<const ReplayEntry*> replays;
  };
  std::map<std::pair<double, std::string>, Row> rows;
  for (const EpisodeRecord& r : records) {
    Row& row = rows[{r.speed, r.planner}];
    ++row.episodes;
    if (r.outcome == sim::EpisodeOutcome::kSuccess) ++row.successes, row.min_safety += r.metrics.min_clearance_m;
  }
  for (const ReplayEntry& e : replays) rows[{e.record.speed, e.record.planner}].replays.push_back(&e);
  std::ostringstream os;
  os << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escape_html(title)
     << "</title>\n<style>body{font:14px/1.45 system-ui,sans-serif;margin:24px;color:#1d2127}"
        "table{border-collapse:collapse;margin:12px 0}td,th{border:1px solid #cfd4da;padding:4px 8px;text-align:left}"
        "th{background:#eef1f4}.success{color:#1f8a4c}.failure{color:#c62828}.note{color:#b26a00}</style></head><body>\n"
     << "<h1>" << escape_html(title) << "</h1>\n<p>" << replays.size()
     << " replays, each one self-contained page (open it in any browser, offline). A row of the benchmark's table "
        "links the episodes of that planner and speed that were replayed.</p>\n"
     << "<table><tr><th>speed</th><th>planner</th><th>success</th><th>Min. Safety (m)</th><th>replays</th></tr>\n";
  std::vector<double> speeds;
  for (const auto& [key, row] : rows)
    if (std::find(speeds.begin(), speeds.end(), key.first) == speeds.end()) speeds.push_back(key.first);
  std::vector<EpisodeRecord> named = records;
  for (const ReplayEntry& e : replays) named.push_back(e.record);
  const std::vector<std::string> order = planner_order(named);
  for (double v : speeds)
    for (const std::string& name : order) {
      const auto it = rows.find({v, name});
      if (it == rows.end()) continue;
      const Row& row = it->second;
      os << "<tr><td>" << fixed(v, 1) << " m/s</td><td>" << escape_html(name) << "</td><td>";
      if (row.episodes > 0)
        os << row.successes << " / " << row.episodes << " (" << fixed(100.0 * row.successes / row.episodes, 0) << "%)";
      os << "</td><td>" << (row.successes > 0 ? fixed(row.min_safety / row.successes, 2) : "–") << "</td><td>";
      for (const ReplayEntry* e : row.replays) {
        const bool ok = e->record.outcome == sim::EpisodeOutcome::kSuccess;
        os << "<a class=\"" << (ok ? "success" : "failure") << "\" href=\"" << escape_html(e->file) << "\">"
           << e->record.episode << " (" << sim::to_string(e->record.outcome) << ")</a> ";
      }
      os << "</td></tr>\n";
    }
  os << "</table>\n<table><tr><th>episode</th><th>map seed</th><th>planner</th><th>speed</th><th>outcome</th>"
        "<th>time (s)</th><th>Min. Safety (m)</th><th>page</th></tr>\n";
  for (const ReplayEntry& e : replays) {
    const EpisodeRecord& r = e.record;
    os << "<tr><td>" << r.episode << "</td><td>" << r.map_seed << "</td><td>" << escape_html(r.planner) << "</td><td>"
       << fixed(r.speed, 1) << " m/s</td><td class=\"" << (r.outcome == sim::EpisodeOutcome::kSuccess ? "success" : "failure")
       << "\">" << sim::to_string(r.outcome) << "</td><td>" << fixed(r.sim_time_s, 2) << "</td><td>"
       << fixed(r.metrics.min_clearance_m, 2) << "</td><td><a href=\"" << escape_html(e.file) << "\">" << escape_html(e.file)
       << "</a>" << (e.mismatch.empty() ? "" : " <span class=\"note\">replayed flight differs: " + escape_html(e.mismatch) + "</span>")
       << "</td></tr>\n";
  }
  os << "</table>\n</body></html>\n";
  return os.str();
}

void validate_replay_spec(const std::string& spec) { (void)pick_replays({}, spec); }

std::vector<std::size_t> pick_replays(const std::vector<EpisodeRecord>& records, const std::string& spec) {
  std::vector<std::size_t> out;
  if (spec == "all" || spec == "failures") {
    for (std::size_t i = 0; i < records.size(); ++i)
      if (spec == "all" || records[i].outcome != sim::EpisodeOutcome::kSuccess) out.push_back(i);
    return out;
  }
  std::vector<long> episodes;
  std::stringstream ss(spec);
  for (std::string item; std::getline(ss, item, ',');) {
    std::size_t used = 0;
    long e = -1;
    try {
      e = std::stol(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size() || e < 0 || e > 1000000)
      throw error("--replay takes failures, all or episode numbers like 3,7,12 (each in [0, 1000000]); got '",
                  spec, "'");
    episodes.push_back(e);
  }
  if (episodes.empty()) throw error("--replay takes failures, all or episode numbers like 3,7,12; got '", spec, "'");
  for (std::size_t i = 0; i < records.size(); ++i)
    if (std::find(episodes.begin(), episodes.end(), records[i].episode) != episodes.end()) out.push_back(i);
  return out;
}

}  // namespace saga::bench
