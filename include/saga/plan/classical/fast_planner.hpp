#pragma once
// Fast-planner in this project's harness (Zhou et al. 2019; docs/reference.md, Fast-planner), from the same depth
// frames and odometry every planner gets, with the replanning rules of
// saga/plan/classical/classical_planner.hpp (replan after replan_interval_s on a trajectory). A replan
// searches a kinodynamic path towards the goal (saga/plan/search/kino_astar.hpp: 7 m out or to the goal
// by the one-shot), fits a B-spline to it (control points control_spacing_m / max_vel apart in
// time), computes the ESDF of the map around it (saga/mapping/local_esdf.hpp) and optimises the
// spline on it (saga/plan/classical/fast_optimizer.hpp); a result that still passes a blocked cell is
// refused, and the fitted spline before the optimisation is tried in its place.
#include "saga/plan/classical/classical_planner.hpp"
#include "saga/plan/classical/fast_optimizer.hpp"

namespace saga::plan {

class FastPlanner : public ClassicalPlanner {
 public:
  FastPlanner(const FastOptions& options, const mapping::OccupancyConfig& map, const world::CameraConfig& camera);
  std::string name() const override { return "fast-planner"; }

 protected:
  std::optional<UniformBspline> replan(const Vec3& p, const Vec3& v, const Vec3& a, const Vec3& goal,
                                       PlanResult& result) override;

 private:
  FastOptions options_;
};

}  // namespace saga::plan
