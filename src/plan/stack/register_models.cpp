// The registry's entry of the networks' model files (a build with LibTorch): NAME flies
// models_dir/NAME.pt, a path flies that file (saga/plan/stack/planner_registry.hpp).
#include "saga/core/error.hpp"
#include "saga/plan/learned/learned_planner.hpp"
#include "saga/plan/privileged/oracle_scored_planner.hpp"
#include "saga/plan/stack/planner_registry.hpp"

namespace saga::plan {

void register_model_planners(PlannerRegistry& registry) {
  PlannerEntry e;
  e.summary = "a network's model file: NAME for models_dir/NAME.pt (saga, saga-noppe, yopo, ...) or a path to a .pt";
  e.oracle = e.guide = true;
  e.make = [&registry](const PlannerSpec& spec, const FlightStackConfig& c, double speed_mps) -> std::unique_ptr<Planner> {
    registry.refuse_unknown_model(spec, c.models_dir);
    const std::string path = spec.model_path(c.models_dir);
    LearnedPlannerOptions o;
    o.speed_mps = speed_mps;
    o.threads = c.threads;
    auto learned = LearnedPlanner::from_file(path, o);
    // The benchmark labels a flight with the planner's name: a file named after an architecture
    // must hold that architecture, or a saga network would be reported as YOPO.
    for (const char* arch : {"saga", "saga-noppe", "yopo"})
      if (spec.base == arch && learned->name() != arch)
        throw error("model file '", path, "' holds a ", learned->name(), " network, not ", arch,
                    ": fly it under its own name (copy it to ", c.models_dir, "/", learned->name(), ".pt or to another name)");
    if (!spec.oracle) return learned;
    const MotionLimits trained = learned->training_limits();
    return std::make_unique<OracleScoredPlanner>(std::move(learned), trained, c.weights, speed_mps);
  };
  registry.add(std::move(e));
}

}  // namespace saga::plan
