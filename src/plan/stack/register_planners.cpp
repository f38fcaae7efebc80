// The registry's entries of the planners every build has: the privileged expert, the classical
// planners and exported networks (saga/plan/stack/planner_registry.hpp).
#include "saga/plan/classical/ego_planner.hpp"
#include "saga/plan/classical/fast_planner.hpp"
#include "saga/plan/onnx/onnx_planner.hpp"
#include "saga/plan/privileged/expert_planner.hpp"
#include "saga/plan/privileged/oracle_scored_planner.hpp"
#include "saga/plan/stack/planner_registry.hpp"

namespace saga::plan {

void register_privileged_planners(PlannerRegistry& registry) {
  PlannerEntry e;
  e.name = "expert";
  e.summary = "the lattice ranked by the training cost on the true obstacle distances (privileged)";
  e.guide = true;
  e.no_oracle = "the expert ranks on the true map already";
  e.make = [](const PlannerSpec&, const FlightStackConfig& c, double speed_mps) -> std::unique_ptr<Planner> {
    ExpertPlannerOptions o;
    o.lattice = c.lattice;
    o.limits = c.limits;
    o.weights = c.weights;
    o.speed_mps = speed_mps;
    return std::make_unique<ExpertPlanner>(o);
  };
  registry.add(std::move(e));
}

namespace {

// A classical planner's entry: its options from the stack's config, at the flight's speed.
template <class PlannerT, class OptionsT>
PlannerEntry classical_entry(const char* name, const char* summary, OptionsT FlightStackConfig::*options) {
  PlannerEntry e;
  e.name = name;
  e.summary = summary;
  e.no_oracle = "+oracle ranks a network's candidates";
  e.no_guide = "+guide steers a lattice planner; the classical planners search their own map";
  e.make = [options](const PlannerSpec&, const FlightStackConfig& c, double speed_mps) -> std::unique_ptr<Planner> {
    OptionsT o = c.*options;
    if (speed_mps > 0) o.max_vel_mps = speed_mps;  // at the flight's speed
    return std::make_unique<PlannerT>(o, c.map, c.camera);
  };
  return e;
}

}  // namespace

void register_classical_planners(PlannerRegistry& registry) {
  registry.add(classical_entry<EgoPlanner>(
      "ego-planner", "EGO-Planner: gradient-based B-spline optimisation over its own occupancy map", &FlightStackConfig::ego));
  registry.add(classical_entry<FastPlanner>(
      "fast-planner", "Fast-Planner: kinodynamic A* and B-spline optimisation over its own occupancy map",
      &FlightStackConfig::fast));
}

void register_onnx_planners(PlannerRegistry& registry) {
  PlannerEntry e;
  e.name = "onnx:";
  e.summary = "a network exported by saga export, run by OpenCV's DNN module (no LibTorch)";
  e.oracle = e.guide = true;
  e.make = [](const PlannerSpec& spec, const FlightStackConfig& c, double speed_mps) -> std::unique_ptr<Planner> {
    OnnxPlannerOptions o;
    o.speed_mps = speed_mps;
    o.threads = c.threads;
    auto onnx = OnnxPlanner::from_file(spec.onnx_path(), o);
    if (!spec.oracle) return onnx;
    const MotionLimits trained = onnx->training_limits();
    return std::make_unique<OracleScoredPlanner>(std::move(onnx), trained, c.weights, speed_mps);
  };
  registry.add(std::move(e));
}

}  // namespace saga::plan
