#pragma once
// The planner stack a flight flies, the same in saga eval, saga demo, saga plan --as-flown and on
// a vehicle: a base planner (a network, or the privileged expert), optionally ranked on the true
// map (+oracle), optionally choosing through the depth check (+check), and the arrival stop that
// ends every flight. The typed configuration lives here, the name grammar in
// saga/plan/planner_spec.hpp; saga/plan/stack/planner_registry.hpp knows every base planner and
// saga/plan/stack/flight_planner.hpp builds a name's stack.
#include <memory>
#include <string>

#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/trajectory_cost.hpp"
#include "saga/mapping/occupancy_map.hpp"
#include "saga/plan/classical/options.hpp"
#include "saga/plan/guide/guided_planner.hpp"
#include "saga/plan/planner.hpp"
#include "saga/plan/planner_spec.hpp"
#include "saga/plan/safety/arrival_planner.hpp"
#include "saga/plan/safety/depth_check.hpp"
#include "saga/plan/safety/depth_filter.hpp"
#include "saga/world/camera.hpp"

namespace saga::plan {

// Everything the stack reads, typed; YAML is read once, at the application's edge.
struct FlightStackConfig {
  MotionLimits limits;                // section limits: the training speed the flight's limits scale from
  LatticeConfig lattice;              // the expert's anchor lattice
  CostWeights weights;                // the expert's and +oracle's ranking cost
  world::CameraConfig camera;         // the camera of the depth frames
  CheckOptions check;                 // section check (check.enabled: a plain name flies it too)
  ArrivalOptions arrival;             // section arrival
  DepthFilterOptions depth_filter;    // section depth_filter (every planner plans on the filtered frame)
  GuideOptions guide;                 // section guide (NAME+guide)
  EgoOptions ego;                     // section ego (max_vel_mps: the flight's speed replaces it)
  FastOptions fast;                   // section fast (the same)
  mapping::OccupancyConfig map;       // section map: the classical planners' local map
  std::string models_dir = "models";  // where a model name's NAME.pt is (read_flight_stack_config: find_models_dir's)
  int threads = 1;                    // intra-op threads of a network

  void validate() const;  // throws saga::Error naming the bad field
};

// Sections limits, lattice, cost, camera, check and arrival of `config`, validated.
// `models_dir`: where model names are looked up, "" for planner_registry.hpp's find_models_dir.
FlightStackConfig read_flight_stack_config(const Config& config, const std::string& models_dir = "");

// `base` with the wrappers of a flight at `speed_mps` (0 = the training speed of config.limits):
// the depth check when `check` or config.check.enabled, then the guide when `guide` (so that the
// check chooses among candidates for the carrot, and the arrival stop sees the true goal), then
// the arrival stop unless
// config.arrival is disabled (both keep to config.limits scaled to the speed), and outermost the
// speckle filter when config.depth_filter is enabled.
std::unique_ptr<Planner> wrap_flight_stack(std::unique_ptr<Planner> base, bool check, const FlightStackConfig& config,
                                           double speed_mps, bool guide = false);

}  // namespace saga::plan
