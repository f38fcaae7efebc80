#pragma once
// Ego-planner in this project's harness (Zhou et al. 2021; REFERENCE.md 2), from the same depth
// frames and odometry every planner gets: each request fuses its frame into the local occupancy
// map, then Ego-planner's replanning rules decide (its FSM's EXEC_TRAJ):
// - the collision check over the first check_fraction of the current trajectory finds a blocked
//   point less than emergency_s ahead: emergency stop (the brake, PlanSource::kBrake);
//   farther ahead: replan;
// - more than replan_distance_m flown since the last plan, and the goal farther than
//   no_replan_goal_m: replan; the trajectory ran out: replan;
// - else the rest of the current B-spline is flown on (PlanSource::kKeep).
// A replan fits a B-spline (control points control_spacing_m / max_vel apart in time) to a
// quintic from the reference state to the local target (local_target_m ahead on the line to the
// goal, moving at max_vel, or the goal at rest), optimises it (saga/plan/ego_optimizer.hpp) and
// flies it (PlanSource::kSpline); when that fails the current trajectory is kept while it is
// clear. The planning latency covers all of it; PlanResult::parts splits off the map fusion, the
// A* searches and the L-BFGS optimisation.
#include <optional>

#include "saga/core/bspline.hpp"
#include "saga/mapping/occupancy_map.hpp"
#include "saga/plan/ego_optimizer.hpp"
#include "saga/plan/planner.hpp"
#include "saga/world/camera.hpp"

namespace saga::plan {

class EgoPlanner : public Planner {
 public:
  EgoPlanner(const EgoOptions& options, const mapping::OccupancyConfig& map, const world::CameraConfig& camera);
  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return "ego-planner"; }
  void reset() override;  // a new flight: an empty map, no trajectory

  const mapping::OccupancyMap& map() const { return map_; }

 private:
  // The current trajectory, in the world.
  struct Flying {
    UniformBspline spline;  // world frame
    double t_start;         // when it was planned (request clock)
    Vec3 start;             // where
  };

  std::optional<UniformBspline> replan(const Vec3& p, const Vec3& v, const Vec3& a, const Vec3& goal,
                                       PlanResult& result);
  // The first time (trajectory clock) in [from, to] at which the spline is blocked.
  std::optional<double> first_collision(const UniformBspline& b, double from, double to) const;

  EgoOptions options_;
  mapping::OccupancyConfig map_config_;
  world::CameraConfig camera_;
  mapping::OccupancyMap map_;
  std::optional<Flying> flying_;
};

}  // namespace saga::plan
