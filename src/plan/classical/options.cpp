#include "saga/plan/classical/options.hpp"

#include <cmath>
#include <utility>

#include "saga/core/error.hpp"

namespace saga::plan {

namespace {

// The replanning fields both planners have, named as SECTION.KEY.
void validate_replan_fields(const char* section, double check_fraction, double emergency_s) {
  if (!(check_fraction > 0 && check_fraction <= 1))
    throw error(section, ".check_fraction must be in (0, 1], got ", check_fraction);
  if (!(emergency_s > 0) || !std::isfinite(emergency_s)) throw error(section, ".emergency_s must be > 0, got ", emergency_s);
}

}  // namespace

void ReplanRules::validate() const {
  if (!(check_fraction > 0 && check_fraction <= 1) || !(emergency_s > 0) || !(brake_acc_mps2 > 0) ||
      !(replan_distance_m >= 0) || !(replan_interval_s >= 0))
    throw error("replanning rules: check_fraction in (0, 1], emergency_s and brake_acc_mps2 > 0, distances >= 0");
}

void EgoOptions::validate() const {
  const auto positive = [](double v, const char* key) {
    if (!(v > 0) || !std::isfinite(v)) throw error("ego.", key, " must be > 0, got ", v);
  };
  positive(control_spacing_m, "control_spacing_m");
  positive(max_vel_mps, "max_vel_mps");
  positive(max_acc_mps2, "max_acc_mps2");
  positive(local_target_m, "local_target_m");
  positive(clearance_m, "clearance_m");
  positive(replan_distance_m, "replan_distance_m");
  validate_replan_fields("ego", check_fraction, emergency_s);
  for (auto [v, key] : {std::pair{lambda_smooth, "lambda_smooth"}, std::pair{lambda_collision, "lambda_collision"},
                        std::pair{lambda_feasibility, "lambda_feasibility"}, std::pair{no_replan_goal_m, "no_replan_goal_m"}})
    if (!(v >= 0) || !std::isfinite(v)) throw error("ego.", key, " must be >= 0, got ", v);
  if (lbfgs_memory < 1 || lbfgs_memory > 100) throw error("ego.lbfgs_memory must be in [1, 100], got ", lbfgs_memory);
  if (lbfgs_iterations < 1 || lbfgs_iterations > 100000)
    throw error("ego.lbfgs_iterations must be in [1, 100000], got ", lbfgs_iterations);
  if (max_rebounds < 0 || max_rebounds > 1000) throw error("ego.max_rebounds must be in [0, 1000], got ", max_rebounds);
  if (search.max_expansions < 1 || !(search.time_limit_s > 0))
    throw error("ego: the A* limits must be > 0, got ", search.max_expansions, " expansions and ", search.time_limit_s, " s");
}

EgoOptions read_ego_options(const Config& config) {
  EgoOptions o;
  SectionReader(config.section("ego"), config.source() + ": ego")
      .field("control_spacing_m", o.control_spacing_m)
      .field("max_vel_mps", o.max_vel_mps)
      .field("max_acc_mps2", o.max_acc_mps2)
      .field("local_target_m", o.local_target_m)
      .field("lambda_smooth", o.lambda_smooth)
      .field("lambda_collision", o.lambda_collision)
      .field("lambda_feasibility", o.lambda_feasibility)
      .field("clearance_m", o.clearance_m)
      .field("lbfgs_memory", o.lbfgs_memory)
      .field("lbfgs_iterations", o.lbfgs_iterations)
      .field("max_rebounds", o.max_rebounds)
      .field("replan_distance_m", o.replan_distance_m)
      .field("no_replan_goal_m", o.no_replan_goal_m)
      .field("check_fraction", o.check_fraction)
      .field("emergency_s", o.emergency_s)
      .field("search_max_expansions", o.search.max_expansions)
      .field("search_time_limit_s", o.search.time_limit_s)
      .finish();
  o.validate();
  return o;
}

void FastOptions::validate() const {
  for (auto [v, key] : {std::pair{max_vel_mps, "max_vel_mps"}, std::pair{max_acc_mps2, "max_acc_mps2"},
                        std::pair{control_spacing_m, "control_spacing_m"}, std::pair{dist0_m, "dist0_m"},
                        std::pair{tau_s, "tau_s"}, std::pair{w_time, "w_time"}, std::pair{horizon_m, "horizon_m"},
                        std::pair{replan_interval_s, "replan_interval_s"}})
    if (!(v > 0) || !std::isfinite(v)) throw error("fast.", key, " must be > 0, got ", v);
  for (auto [v, key] : {std::pair{lambda_smooth, "lambda_smooth"}, std::pair{lambda_dist, "lambda_dist"},
                        std::pair{lambda_feas, "lambda_feas"}, std::pair{lambda_end, "lambda_end"},
                        std::pair{lambda_heu, "lambda_heu"}, std::pair{max_time_s, "max_time_s"}})
    if (!(v >= 0) || !std::isfinite(v)) throw error("fast.", key, " must be >= 0, got ", v);
  if (max_evaluations < 1 || max_evaluations > 100000)
    throw error("fast.max_evaluations must be in [1, 100000], got ", max_evaluations);
  if (realloc_passes < 0 || realloc_passes > 100) throw error("fast.realloc_passes must be in [0, 100], got ", realloc_passes);
  if (!(realloc_max_ratio > 1 && realloc_max_ratio <= 10))
    throw error("fast.realloc_max_ratio must be in (1, 10], got ", realloc_max_ratio);
  if (max_expansions < 1) throw error("fast.max_expansions must be >= 1, got ", max_expansions);
  validate_replan_fields("fast", check_fraction, emergency_s);
}

FastOptions read_fast_options(const Config& config) {
  FastOptions o;
  SectionReader(config.section("fast"), config.source() + ": fast")
      .field("max_vel_mps", o.max_vel_mps)
      .field("max_acc_mps2", o.max_acc_mps2)
      .field("control_spacing_m", o.control_spacing_m)
      .field("lambda_smooth", o.lambda_smooth)
      .field("lambda_dist", o.lambda_dist)
      .field("lambda_feas", o.lambda_feas)
      .field("lambda_end", o.lambda_end)
      .field("dist0_m", o.dist0_m)
      .field("max_evaluations", o.max_evaluations)
      .field("max_time_s", o.max_time_s)
      .field("realloc_passes", o.realloc_passes)
      .field("realloc_max_ratio", o.realloc_max_ratio)
      .field("tau_s", o.tau_s)
      .field("w_time", o.w_time)
      .field("lambda_heu", o.lambda_heu)
      .field("horizon_m", o.horizon_m)
      .field("max_expansions", o.max_expansions)
      .field("replan_interval_s", o.replan_interval_s)
      .field("check_fraction", o.check_fraction)
      .field("emergency_s", o.emergency_s)
      .finish();
  o.validate();
  return o;
}

// Ego-planner replans after a distance flown, Fast-planner (as flown here) after a time; both
// brake at their planner's acceleration limit. In ReplanRules' order: distance, interval,
// no-replan radius, checked share, emergency time, brake.
ReplanRules replan_rules(const EgoOptions& o) {
  return {o.replan_distance_m, 0.0, o.no_replan_goal_m, o.check_fraction, o.emergency_s, o.max_acc_mps2};
}

ReplanRules replan_rules(const FastOptions& o) {
  return {0.0, o.replan_interval_s, ReplanRules{}.no_replan_goal_m, o.check_fraction, o.emergency_s, o.max_acc_mps2};
}

}  // namespace saga::plan
