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
#include "saga/plan/classical/options.hpp"
#include "saga/plan/planner.hpp"
#include "saga/world/camera.hpp"

namespace saga::plan {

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
