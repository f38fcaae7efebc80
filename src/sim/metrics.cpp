#include "saga/sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "saga/core/error.hpp"
#include "saga/plan/planner.hpp"

namespace saga::sim {

FlightMetrics compute_metrics(const std::vector<TracePoint>& trace, const world::World& world) {
  FlightMetrics m;
  if (trace.size() < 2) throw error("flight metrics need at least 2 trace points, got ", trace.size());
  m.time_s = trace.back().t - trace.front().t;
  double clearance_sum = 0.0;
  m.min_clearance_m = std::numeric_limits<double>::infinity();
  int planned = 0;
  double latency_sum = 0.0;
  std::optional<std::pair<plan::PlanSource, int>> previous;
  int switches = 0, decisions = 0;
  for (size_t k = 0; k < trace.size(); ++k) {
    const TracePoint& p = trace[k];
    const double d = world.obstacle_distance(p.position);  // Avg./Min. Safety: not the ground
    clearance_sum += d;
    m.min_clearance_m = std::min(m.min_clearance_m, d);
    m.max_speed_mps = std::max(m.max_speed_mps, p.velocity.norm());
    if (p.planned) {
      if (p.source != plan::PlanSource::kArrival) {  // the planner's own plans, not the shared stop
        ++planned;
        latency_sum += p.planning_latency_ms;
      }
      const std::pair<plan::PlanSource, int> choice(p.source, p.chosen_anchor);
      if (previous && choice != *previous) ++switches;
      previous = choice;
      ++decisions;
    }
    if (k > 0) {
      const TracePoint& q = trace[k - 1];
      const double dt = p.t - q.t;
      if (!(dt > 0.0)) throw error("trace times must increase (point ", k, ")");
      m.length_m += (p.position - q.position).norm();
      const Vec3 jerk = (p.command_acceleration - q.command_acceleration) / dt;  // finite difference
      m.smoothness += jerk.squaredNorm() * dt;
    }
  }
  m.avg_clearance_m = clearance_sum / static_cast<double>(trace.size());
  m.mean_latency_ms = planned > 0 ? latency_sum / planned : 0.0;
  m.anchor_switch_rate = decisions > 1 ? static_cast<double>(switches) / (decisions - 1) : 0.0;
  return m;
}

}  // namespace saga::sim
