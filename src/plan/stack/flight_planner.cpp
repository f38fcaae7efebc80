#include "saga/plan/stack/flight_planner.hpp"

#include <cmath>

#include "saga/core/error.hpp"

#include "saga/plan/classical/ego_planner.hpp"
#include "saga/plan/classical/fast_planner.hpp"
#include "saga/plan/onnx/onnx_planner.hpp"
#include "saga/plan/privileged/expert_planner.hpp"
#include "saga/plan/privileged/oracle_scored_planner.hpp"
#ifdef SAGA_STACK_WITH_LEARNED
#include "saga/plan/learned/learned_planner.hpp"
#endif

namespace saga::plan {

std::unique_ptr<Planner> make_base_planner(const PlannerSpec& spec, const FlightStackConfig& c, double speed_mps) {
  if (speed_mps < 0 || !std::isfinite(speed_mps)) throw error("planner speed must be >= 0 m/s, got ", speed_mps);
  if (spec.is_expert()) {  // privileged: the training cost on the true obstacle distances
    ExpertPlannerOptions e;
    e.lattice = c.lattice;
    e.limits = c.limits;
    e.weights = c.weights;
    e.speed_mps = speed_mps;
    return std::make_unique<ExpertPlanner>(e);
  }
  if (spec.base == "ego-planner") {  // at the flight's speed
    EgoOptions e = c.ego;
    if (speed_mps > 0) e.max_vel_mps = speed_mps;
    return std::make_unique<EgoPlanner>(e, c.map, c.camera);
  }
  if (spec.base == "fast-planner") {
    FastOptions f = c.fast;
    if (speed_mps > 0) f.max_vel_mps = speed_mps;
    return std::make_unique<FastPlanner>(f, c.map, c.camera);
  }
  if (spec.is_onnx()) {  // an exported network through OpenCV's DNN module: in every build
    OnnxPlannerOptions o;
    o.speed_mps = speed_mps;
    o.threads = c.threads;
    auto onnx = OnnxPlanner::from_file(spec.onnx_path(), o);
    if (!spec.oracle) return onnx;
    const MotionLimits trained = onnx->training_limits();
    return std::make_unique<OracleScoredPlanner>(std::move(onnx), trained, c.weights, speed_mps);
  }
#ifndef SAGA_STACK_WITH_LEARNED
  throw error("planner '", spec.base, "': this build of saga has no LibTorch, so it cannot fly a model file; ",
              "it flies expert, ego-planner, fast-planner and onnx:FILE (rebuild with -DSAGA_WITH_TORCH=ON for the networks)");
#else
  LearnedPlannerOptions o;
  o.speed_mps = speed_mps;
  o.threads = c.threads;
  auto learned = LearnedPlanner::from_file(spec.model_path(c.models_dir), o);
  // The benchmark labels a flight with the planner's name: a file named after an architecture
  // must hold that architecture, or a saga network would be reported as YOPO.
  for (const char* arch : {"saga", "saga-noppe", "yopo"})
    if (spec.base == arch && learned->name() != arch)
      throw error("model file '", spec.model_path(c.models_dir), "' holds a ", learned->name(), " network, not ", arch,
                  ": fly it under its own name (copy it to ", c.models_dir, "/", learned->name(),
                  ".pt or to another name)");
  if (!spec.oracle) return learned;
  const MotionLimits trained = learned->training_limits();
  return std::make_unique<OracleScoredPlanner>(std::move(learned), trained, c.weights, speed_mps);
#endif
}

std::unique_ptr<Planner> make_flight_planner(const std::string& name, const FlightStackConfig& c, double speed_mps) {
  const PlannerSpec spec = PlannerSpec::parse(name);
  return wrap_flight_stack(make_base_planner(spec, c, speed_mps), spec.check, c, speed_mps, spec.guide);
}

}  // namespace saga::plan
