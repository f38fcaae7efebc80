#include "saga/bench/tables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/plan/planner_spec.hpp"

namespace saga::bench {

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

}  // namespace

std::map<std::pair<double, std::string>, Aggregate> aggregate(const std::vector<EpisodeRecord>& records) {
  std::map<std::pair<double, std::string>, Aggregate> m;
  for (const auto& r : records) {
    Aggregate& a = m[{r.speed, r.planner}];
    ++a.episodes;
    a.latency += r.metrics.mean_latency_ms;
    a.collisions += r.outcome == sim::EpisodeOutcome::kCollision;
    a.timeouts += r.outcome == sim::EpisodeOutcome::kTimeout;
    a.stalls += r.stalls;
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

std::pair<double, double> wilson_interval(int successes, int episodes, double z) {
  if (episodes <= 0) return {0.0, 1.0};
  const double n = episodes, p = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half), successes == episodes ? 1.0 : std::min(1.0, centre + half)};
}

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
    // Each selection after its unguided twin: NAME, NAME+guide, ...; +oracle, then +check.
    return std::pair<int, int>(2 * (spec.check ? 2 : spec.oracle ? 1 : 0) + (spec.guide ? 1 : 0),
                               static_cast<int>(at - paper.begin()));
  };
  std::stable_sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  return names;
}

std::string results_csv(const std::vector<EpisodeRecord>& records) {
  std::ostringstream os;
  os << "speed_mps,planner,episodes,successes,success_rate,time_s,length_m,avg_safety_m,min_safety_m,smoothness,"
        "latency_ms,collisions,timeouts,stalls\n";
  for (const auto& [key, a] : aggregate(records)) {
    os << num(key.first) << "," << key.second << "," << a.episodes << "," << a.successes << ","
       << csv_num(static_cast<double>(a.successes) / a.episodes) << "," << csv_num(a.time) << "," << csv_num(a.length)
       << "," << csv_num(a.avg_safety) << "," << csv_num(a.min_safety) << "," << csv_num(a.smoothness) << ","
       << csv_num(a.latency) << "," << a.collisions << "," << a.timeouts << "," << a.stalls << "\n";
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
      {"Collisions / Timeouts", false, nullptr, false},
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
      if (!row.value) {  // the failures, as counts of flights (and the guide's escapes)
        os << "| | " << row.label << " |";
        for (const auto& n : names) {
          const auto it = agg.find({v, n});
          if (it == agg.end()) {
            os << " – |";
            continue;
          }
          os << " " << it->second.collisions << " / " << it->second.timeouts;
          if (it->second.stalls > 0) os << " (" << it->second.stalls << " stalls)";
          os << " |";
        }
        os << "\n";
        continue;
      }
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
        "NAME+check chooses through this project's depth check, NAME+guide steers along a route over the map it "
        "fuses (docs/guidance.md). Collisions / Timeouts count flights; stalls are the guide's escapes.\n";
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
