#pragma once
// The terminal phase, the same for every planner: once the goal is within `radius_m`, fly one
// quintic from the vehicle's state to the goal at rest, as fast as the flight's speed and
// acceleration limits allow, when the depth image shows that path clear; otherwise (or farther
// out) the wrapped planner plans as usual. The anchor lattice has no candidate that ends at rest
// at a point, so without this a planner that reaches the goal's neighbourhood at speed circles
// it. The classical planners end the same way: Ego-planner's local target becomes the goal at
// rest once it is within 7.5 m, Fast-planner tries an analytic one-shot to the goal
// (REFERENCE.md 2 and 3).
//
// "Clear" is path_clear_in_depth (saga/plan/depth_check.hpp), with the options' clearance.
#include <memory>

#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
#include "saga/plan/depth_check.hpp"
#include "saga/plan/planner.hpp"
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
};

ArrivalOptions read_arrival_options(const Config& config);

// The stop: a quintic from `start` (body frame, at the origin) to `goal_body` at rest whose speed
// and acceleration stay within `limits` (or within the start's own speed and acceleration where
// those are higher), with the shortest such duration on the options' grid; nullopt when there is
// none up to max_duration_s.
std::optional<Quintic> arrival_trajectory(const State& start, const Vec3& goal_body, const MotionLimits& limits,
                                          const ArrivalOptions& options);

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

// `base` with the configuration's terminal phase (section `arrival`) for a flight at `speed_mps`
// (0 = the training speed of section `limits`): the limits are those of section `limits` scaled
// to the speed, the camera that of section `camera`. Returns `base` itself when it is disabled.
std::unique_ptr<Planner> with_arrival(std::unique_ptr<Planner> base, const Config& config, double speed_mps);

}  // namespace saga::plan
