#pragma once
// The options of the classical planners, each field read and validated in one place
// (src/plan/classical/options.cpp): the replanning rules both fly, Ego-planner's (section `ego`)
// and Fast-planner's (section `fast`). Their sources and defaults: docs/reference.md.
#include "saga/core/config.hpp"
#include "saga/plan/search/grid_astar.hpp"

namespace saga::plan {

// When the classical shell (saga/plan/classical/classical_planner.hpp) replans, keeps or brakes.
struct ReplanRules {
  double replan_distance_m = 0.0;   // > 0: replan after this far flown on the current trajectory
  double replan_interval_s = 0.0;   // > 0: replan after this long on it
  double no_replan_goal_m = 2.0;    // ... while farther than this from the goal
  double check_fraction = 2.0 / 3.0;  // the collision check covers this share of the trajectory
  double emergency_s = 1.0;         // a collision nearer than this: emergency stop
  double brake_acc_mps2 = 3.0;      // the emergency brake's deceleration

  void validate() const;  // throws saga::Error: check_fraction in (0, 1], emergency_s and brake_acc_mps2 > 0, the rest >= 0
};

struct EgoOptions {
  double control_spacing_m = 0.4;  // control points this far apart at full speed
  double max_vel_mps = 2.0;        // per axis; the benchmark sets the tested speed
  double max_acc_mps2 = 3.0;       // per axis
  double local_target_m = 7.5;     // the local target this far ahead on the line to the goal
  double lambda_smooth = 1.0, lambda_collision = 0.5, lambda_feasibility = 0.1;
  double clearance_m = 0.5;        // sf of the collision term
  int lbfgs_memory = 16;
  int lbfgs_iterations = 200;
  int max_rebounds = 20;
  double replan_distance_m = 1.5;  // replan after this far flown on the current trajectory
  double no_replan_goal_m = 2.0;   // ... while farther than this from the goal
  double check_fraction = 2.0 / 3.0;  // the collision check covers this share of the trajectory
  double emergency_s = 1.0;        // a collision nearer than this: emergency stop
  GridSearchLimits search;

  void validate() const;  // throws saga::Error naming the bad field (as ego.KEY)
};

EgoOptions read_ego_options(const Config& config);  // section `ego`

struct FastOptions {
  double max_vel_mps = 3.0;       // per axis; the benchmark sets the tested speed
  double max_acc_mps2 = 2.0;      // per axis
  double control_spacing_m = 0.4;  // control points this far apart at full speed (as Ego-planner)
  double lambda_smooth = 10.0, lambda_dist = 5.0, lambda_feas = 1e-5, lambda_end = 0.01;
  double dist0_m = 0.4;           // the distance term acts below this
  int max_evaluations = 300;
  double max_time_s = 0.0;        // 0 = no wall-clock limit (deterministic)
  int realloc_passes = 3;
  double realloc_max_ratio = 1.1;
  // The search (saga/plan/search/kino_astar.hpp), and the replanning.
  double tau_s = 0.6, w_time = 10.0, lambda_heu = 5.0, horizon_m = 7.0;
  int max_expansions = 20000;
  double replan_interval_s = 1.0;  // replan after this long on the current trajectory
  double check_fraction = 2.0 / 3.0, emergency_s = 1.0;

  void validate() const;  // throws saga::Error naming the bad field (as fast.KEY)
};

FastOptions read_fast_options(const Config& config);  // section `fast`

// The replanning rules each planner flies by.
ReplanRules replan_rules(const EgoOptions& options);
ReplanRules replan_rules(const FastOptions& options);

}  // namespace saga::plan
