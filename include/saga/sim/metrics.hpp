#pragma once
// The benchmark's flight metrics (docs/benchmark.md): time, path length, mean and minimum distance to the
// nearest obstacle, smoothness = integral of |d a_ref / dt|^2 from the commanded acceleration at
// the control rate (YOPO's evaluator), and planning latency.
#include <vector>

#include "saga/core/types.hpp"
#include "saga/plan/planner.hpp"
#include "saga/world/world.hpp"

namespace saga::sim {

struct TracePoint {
  double t = 0.0;                          // s since the start
  Vec3 position = Vec3::Zero();            // true, world
  Vec3 velocity = Vec3::Zero();            // true, world
  Vec3 command_position = Vec3::Zero();    // reference, world
  Vec3 command_velocity = Vec3::Zero();
  Vec3 command_acceleration = Vec3::Zero();
  double yaw_rad = 0.0;
  bool planned = false;                    // a new plan was flown from this point
  plan::PlanSource source = plan::PlanSource::kLattice;  // where it came from
  int chosen_anchor = -1;                  // its lattice token (kLattice), else -1
  double planning_latency_ms = 0.0;        // of the plan made at this point, 0 if none
};

struct FlightMetrics {
  double time_s = 0.0;
  double length_m = 0.0;
  double avg_clearance_m = 0.0;
  double min_clearance_m = 0.0;
  double smoothness = 0.0;          // m^2 / s^5
  double mean_latency_ms = 0.0;     // over the points the planner planned at (not the shared arrival stop)
  double max_speed_mps = 0.0;
  // Decision consistency: the share of plans whose choice (source and lattice token) differs from
  // the previous plan's.
  double anchor_switch_rate = 0.0;
};

// `trace` sampled at the control rate (uniform spacing; the first interval is taken as dt).
FlightMetrics compute_metrics(const std::vector<TracePoint>& trace, const world::World& world);

}  // namespace saga::sim
