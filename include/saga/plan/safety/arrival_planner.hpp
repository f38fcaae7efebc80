#pragma once
// The terminal phase, the same for every planner: once the goal is within `radius_m`, fly one
// quintic from the vehicle's state to the goal at rest, as fast as the flight's speed and
// acceleration limits allow, when the depth image shows that path clear; otherwise (or farther
// out) the wrapped planner plans as usual. The anchor lattice has no candidate that ends at rest
// at a point, so without this a planner that reaches the goal's neighbourhood at speed circles
// it. The classical planners end the same way: Ego-planner's local target becomes the goal at
// rest once it is within 7.5 m, Fast-planner tries an analytic one-shot to the goal
// (Zhou et al. 2021 and 2019).
//
// "Clear" is check_path_in_depth (saga/plan/safety/depth_frame.hpp), with the options' clearance; the
// stop is arrival_trajectory (saga/plan/manoeuvres.hpp).
#include <memory>

#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
#include "saga/plan/manoeuvres.hpp"
#include "saga/plan/planner.hpp"
#include "saga/plan/safety/depth_frame.hpp"
#include "saga/world/camera.hpp"

namespace saga::plan {

struct ArrivalOptions {
  bool enabled = true;
  double radius_m = 7.5;         // try the stop once the goal is this close (Ego-planner's local target)
  double clearance_m = 0.5;      // from every surface point the depth image sees
  double blind_radius_m = 1.0;   // path samples this close to the vehicle need not be in view
  double duration_step_s = 0.05; // the stop's duration: the shortest feasible one on this grid
  double max_duration_s = 20.0;  // no feasible duration up to this: no stop

  void validate() const;  // throws saga::Error naming the bad field
  StopSearch search() const { return {duration_step_s, max_duration_s}; }
};

ArrivalOptions read_arrival_options(const Config& config);  // section `arrival`, validated

class ArrivalPlanner : public Planner {
 public:
  // `flight_limits`: speed and acceleration limits of the flight (the tested speed), the same for
  // every planner; `camera`: the camera of the depth frames the requests carry.
  ArrivalPlanner(std::unique_ptr<Planner> base, const ArrivalOptions& options, const MotionLimits& flight_limits,
                 const world::CameraConfig& camera);
  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return base_->name(); }
  void reset() override { base_->reset(); }

 private:
  std::unique_ptr<Planner> base_;
  ArrivalOptions options_;
  MotionLimits limits_;
  world::CameraConfig camera_;
};

}  // namespace saga::plan
