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
// "Clear" uses only the frame it is given: every sample of the path (30 or more, at most 0.1 m
// apart) must be in view, in front of the surface its pixel sees, and at least `clearance_m`
// from every surface point the image contains. Samples within `blind_radius_m` of the vehicle
// are exempt: that space is mostly outside a forward camera's view now and was in view of the
// frames before. One frame cannot see the far sides of obstacles nor what lies just outside the
// image, so a path it passes can come a little closer than `clearance_m` on the true map
// (tests/plan/test_arrival.cpp measures how much over seeded scenes).
#include <memory>

#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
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

// Whether a body-frame path is clear in one depth frame, by the rules above. `camera` is the
// camera that took `depth` (intrinsics, extrinsic pitch and offset on the body). Throws
// saga::Error when the image's size is not the camera's.
bool path_clear_in_depth(const Quintic& body_path, const world::DepthImage& depth, const world::CameraConfig& camera,
                         double clearance_m, double blind_radius_m);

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
