#include "saga/plan/stack/sections.hpp"

#include "saga/core/trajectory_cost.hpp"
#include "saga/mapping/occupancy_map.hpp"
#include "saga/model/model_config.hpp"
#include "saga/plan/classical/options.hpp"
#include "saga/plan/guide/guided_planner.hpp"
#include "saga/plan/safety/arrival_planner.hpp"
#include "saga/plan/safety/depth_check.hpp"
#include "saga/plan/safety/depth_filter.hpp"

namespace saga::plan {

void check_planner_sections(const Config& c) {
  read_lattice(c);
  read_motion_limits(c);
  read_cost_weights(c);
  mapping::read_occupancy_config(c);
  model::read_model_config(c);
  read_ego_options(c);
  read_fast_options(c);
  read_check_options(c);
  read_depth_filter_options(c);
  read_arrival_options(c);
  read_guide_options(c);
}

}  // namespace saga::plan
