// The registry's entry of the networks' model files in a build without LibTorch: refused by name,
// with what this build flies instead (saga/plan/stack/planner_registry.hpp).
#include "saga/core/error.hpp"
#include "saga/plan/stack/planner_registry.hpp"

namespace saga::plan {

void register_model_planners(PlannerRegistry& registry) {
  PlannerEntry e;
  e.summary = "a network's model file (needs a build with LibTorch)";
  e.oracle = e.guide = true;
  e.make = [&registry](const PlannerSpec& spec, const FlightStackConfig& c, double) -> std::unique_ptr<Planner> {
    registry.refuse_unknown_model(spec, c.models_dir);
    throw error("planner '", spec.base, "': this build of saga has no LibTorch, so it cannot fly a model file; it flies ",
                registry.known_names_line(""), " (rebuild with -DSAGA_WITH_TORCH=ON for the networks)");
  };
  registry.add(std::move(e));
}

}  // namespace saga::plan
