#pragma once
// What Ego-planner and Fast-planner share in this harness: each request fuses its depth frame
// into the local occupancy map (from the request's pose: odometry on a vehicle), then the
// replanning rules of their FSMs decide:
// - the collision check over the first check_fraction of the current trajectory finds a blocked
//   point less than emergency_s ahead: emergency stop (the brake, PlanSource::kBrake); farther
//   ahead: replan;
// - the trajectory ran out, or more than replan_distance_m flown (or replan_interval_s passed)
//   since the last plan while the goal is farther than no_replan_goal_m: replan;
// - else the rest of the current B-spline is flown on (PlanSource::kKeep).
// A replan is the planner's own (replan()); it is flown as PlanSource::kSpline, and when it fails
// the current trajectory is kept while it is clear. PlanResult::parts splits the latency into map
// fusion, search and optimisation.
#include <optional>

#include "saga/core/bspline.hpp"
#include "saga/mapping/occupancy_map.hpp"
#include "saga/plan/planner.hpp"
#include "saga/world/camera.hpp"

namespace saga::plan {

// The first time in [from, to] at which `b` passes a blocked cell of `map`: samples at most half
// a cell apart at the spline's largest per-axis speed bound, at least `min_samples` intervals;
// samples within `exempt_radius_m` of `exempt_centre` are not checked (a start inside an
// obstacle's inflation may leave it).
std::optional<double> first_blocked(const mapping::OccupancyMap& map, const UniformBspline& b, double from, double to,
                                    int min_samples = 1, const Vec3& exempt_centre = Vec3::Zero(),
                                    double exempt_radius_m = 0.0);

struct ReplanRules {
  double replan_distance_m = 0.0;   // > 0: replan after this far flown on the current trajectory
  double replan_interval_s = 0.0;   // > 0: replan after this long on it
  double no_replan_goal_m = 2.0;    // ... while farther than this from the goal
  double check_fraction = 2.0 / 3.0;  // the collision check covers this share of the trajectory
  double emergency_s = 1.0;         // a collision nearer than this: emergency stop
  double brake_acc_mps2 = 3.0;      // the emergency brake's deceleration
};

class ClassicalPlanner : public Planner {
 public:
  ClassicalPlanner(const ReplanRules& rules, const mapping::OccupancyConfig& map, const world::CameraConfig& camera);
  PlanResult plan(const PlanRequest& request) final;
  void reset() override;  // a new flight: an empty map, no trajectory

  const mapping::OccupancyMap& map() const { return map_; }

 protected:
  // A new world-frame trajectory from the state (p, v, a) towards `goal` on the current map, its
  // parts' times added to result.parts; nullopt when none is found.
  virtual std::optional<UniformBspline> replan(const Vec3& p, const Vec3& v, const Vec3& a, const Vec3& goal,
                                               PlanResult& result) = 0;

 private:
  // The current trajectory, in the world.
  struct Flying {
    UniformBspline spline;  // world frame
    double t_start;         // when it was planned (request clock)
    Vec3 start;             // where
  };
  ReplanRules rules_;
  mapping::OccupancyConfig map_config_;
  world::CameraConfig camera_;
  mapping::OccupancyMap map_;
  std::optional<Flying> flying_;
};

}  // namespace saga::plan
