#include "saga/plan/stack/flight_stack.hpp"

#include "saga/core/error.hpp"
#include "saga/plan/speed_scale.hpp"
#include "saga/plan/stack/planner_registry.hpp"

namespace saga::plan {

void FlightStackConfig::validate() const {
  limits.validate();
  camera.validate();
  check.validate();
  arrival.validate();
  ego.validate();
  fast.validate();
  map.validate();
  guide.validate();
  if (threads < 1 || threads > 1024) throw error("planner threads must be in [1, 1024], got ", threads);
}

FlightStackConfig read_flight_stack_config(const Config& config, const std::string& models_dir) {
  FlightStackConfig c;
  c.limits = read_motion_limits(config);
  c.lattice = read_lattice(config);
  c.weights = read_cost_weights(config);
  c.camera = world::read_camera(config);
  c.check = read_check_options(config);
  c.arrival = read_arrival_options(config);
  c.depth_filter = read_depth_filter_options(config);
  c.guide = read_guide_options(config);
  c.ego = read_ego_options(config);
  c.fast = read_fast_options(config);
  c.map = mapping::read_occupancy_config(config);
  c.models_dir = find_models_dir(models_dir);
  c.validate();
  return c;
}

std::unique_ptr<Planner> wrap_flight_stack(std::unique_ptr<Planner> base, bool check, const FlightStackConfig& c,
                                           double speed_mps, bool guide) {
  const MotionLimits limits = SpeedScale::of(c.limits, speed_mps).limits;
  if (check || c.check.enabled) base = std::make_unique<CheckedPlanner>(std::move(base), c.check, c.camera, limits);
  if (guide) base = std::make_unique<GuidedPlanner>(std::move(base), c.guide, c.map, c.camera, limits);
  if (c.arrival.enabled) base = std::make_unique<ArrivalPlanner>(std::move(base), c.arrival, limits, c.camera);
  if (c.depth_filter.enabled) base = std::make_unique<DepthFilterPlanner>(std::move(base), c.depth_filter);
  return base;
}

}  // namespace saga::plan
