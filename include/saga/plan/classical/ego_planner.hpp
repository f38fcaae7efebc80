#pragma once
// Ego-planner in this project's harness (Zhou et al. 2021, ZJU-FAST-Lab/ego-planner), from the same depth
// frames and odometry every planner gets, with the replanning rules of
// saga/plan/classical/classical_planner.hpp (replan after replan_distance_m flown). A replan fits a
// B-spline (control points control_spacing_m / max_vel apart in time) to a quintic from the
// reference state to the local target (local_target_m ahead on the line to the goal, moving at
// max_vel, or the goal at rest) and optimises it (saga/plan/classical/ego_optimizer.hpp).
#include "saga/plan/classical/classical_planner.hpp"
#include "saga/plan/classical/ego_optimizer.hpp"

namespace saga::plan {

class EgoPlanner : public ClassicalPlanner {
 public:
  EgoPlanner(const EgoOptions& options, const mapping::OccupancyConfig& map, const world::CameraConfig& camera);
  std::string name() const override { return "ego-planner"; }

 protected:
  std::optional<UniformBspline> replan(const Vec3& p, const Vec3& v, const Vec3& a, const Vec3& goal,
                                       PlanResult& result) override;

 private:
  EgoOptions options_;
};

}  // namespace saga::plan
