#include "saga/plan/stack/flight_stack.hpp"

#include "saga/core/error.hpp"
#include "saga/plan/speed_scale.hpp"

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
  c.models_dir = models_dir;
  c.validate();
  return c;
}

namespace {

// Whether `name` ends with `suffix` (and has more before it); if so, removes it.
bool strip_suffix(std::string& name, const std::string& suffix) {
  if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  name.resize(name.size() - suffix.size());
  return true;
}

}  // namespace

PlannerSpec PlannerSpec::parse(const std::string& name) {
  PlannerSpec s;
  s.base = name;
  for (bool found = true; found;) {
    found = false;
    if (!s.check && strip_suffix(s.base, "+check")) s.check = found = true;
    if (!s.oracle && strip_suffix(s.base, "+oracle")) s.oracle = found = true;
    if (!s.guide && strip_suffix(s.base, "+guide")) s.guide = found = true;
  }
  if (s.base.empty() || s.base.find('+') != std::string::npos)
    throw error("planner name '", name, "' is not BASE[+oracle][+guide][+check] (BASE: expert, ego-planner, fast-planner, a model name, a .pt file or onnx:FILE)");
  if (s.is_onnx() && s.onnx_path().empty())
    throw error("planner name '", name, "': onnx:FILE needs the file (e.g. onnx:out/saga.onnx)");
  if (s.oracle && s.is_expert()) throw error("planner name '", name, "': the expert ranks on the true map already");
  if (s.oracle && s.is_classical()) throw error("planner name '", name, "': +oracle ranks a network's candidates");
  if (s.guide && s.is_classical())
    throw error("planner name '", name, "': +guide steers a lattice planner; the classical planners search their own map");
  return s;
}

bool PlannerSpec::is_model_file() const {
  return base.find('/') != std::string::npos || (base.size() > 3 && base.compare(base.size() - 3, 3, ".pt") == 0);
}

std::string PlannerSpec::model_path(const std::string& models_dir) const {
  return is_model_file() ? base : models_dir + "/" + base + ".pt";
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
