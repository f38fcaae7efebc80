#pragma once
// The paper's per-candidate trajectory cost (Training Objective; YOPO, Lu et al., RA-L 2024) in
// double precision for one candidate, and its weights:
//   J = w_s * int |jerk|^2 + w_a * int |acc|^2 + w_c * mean_k exp(-(d(p_k) - d0) / sigma)
//       + w_g * (SmoothL1(|g|, p_T . g_hat) + w_l * |p_T - (p_T . g_hat) g_hat|)
//       [+ w_b * max_k (max(0, d_b - d(p_k)) / d_b)^2]
// The bracketed barrier is this project's, off by default (w_b = 0, the paper's objective): the
// mean over samples hardly sees one close pass (a sample at 0.25 m adds 0.16 of 30 samples'
// worth), so the cheapest candidate may skim an obstacle; the barrier charges the closest one.
// The goal term is YOPO's guidance cost as of December 2025 (its repository TJU-Aerial-Robotics/YOPO): progress along the
// goal direction, plus w_l = 0.5 times the plain Euclidean distance of the end point from the
// start-goal line (vertical offset included), both under w_g. Without the lateral part
// (w_l = 0, YOPO's released weights) an end 10 m out and 20 deg off the goal costs w_g * 0.03
// more than one towards it, less than the score head's error: nothing pulls a flight back.
// Training evaluates the same J batched in LibTorch (saga::train::trajectory_cost, tested equal
// to this one); the privileged expert planner ranks candidates with it.
#include <functional>
#include <string>

#include "saga/core/config.hpp"
#include "saga/core/quintic.hpp"
#include "saga/core/types.hpp"

namespace saga {

struct CostWeights {
  double smoothness = 10.0 / 7776.0;  // 10 / s^5 at s = 6 m/s: integral of |jerk|^2
  double acceleration = 1.0 / 216.0;  // 1 / s^3: integral of |acc|^2
  double safety = 1.0;                // mean over samples of exp(-(d - d0) / sigma)
  double goal = 0.15;                 // w_g: SmoothL1(|g|, p_T . g_hat) + w_l * lateral
  double goal_lateral = 0.5;          // w_l, inside the goal term: p_T's distance from the goal line (0 = none)
  double safety_d0_m = 1.2;
  double safety_sigma_m = 0.6;
  // > 0: a virtual ceiling at this world height is an obstacle (0 = none, YOPO's and the default:
  // its ESDF extends above the map, dataset.esdf_above_m, and the lateral goal term charges a
  // climb). Made J depend on an altitude the network cannot see (experiments used 4).
  double ceiling_m = 0.0;
  int safety_samples = 30;            // at t = T k / n, k = 1..n
  double barrier = 0.0;               // w_b (0 = none, the paper's objective)
  double barrier_m = 0.6;             // d_b: samples closer than this to an obstacle are charged
  double traj = 1.0;                  // w_traj
  double score = 1.0;                 // w_score: SmoothL1(score, J detached), the paper's score loss
  // Not the paper's, off by default: w_rank times a listwise ranking cross-entropy between the
  // candidates' softmax(-J / tau) and softmax(-score / tau) (saga/train/cost.hpp). At score = J it
  // is at its minimum, so it agrees with the regression and weights the order of the candidates.
  double score_ranking = 0.0;         // w_rank (0 = none)
  double ranking_temperature = 0.1;   // tau, in units of J
  // What the score head is trained toward (saga/train/cost.hpp, planner_loss):
  //   "regression"      the paper's SmoothL1(score, J), w_score of it (the default);
  //   "collision_first" YOPO's later objective: a top-1 cross-entropy of softmax(-score) toward
  //                     argmin(J + (max J + 1) x collided), so that every collision-free candidate
  //                     outranks every colliding one; w_score of it;
  //   "both"            the two summed, each w_score of it (this project's: the regression keeps
  //                     the score a cost, the cross-entropy puts colliding candidates last).
  // A candidate is colliding when its true clearance (candidate_clearance, 121 instants) is at or
  // under score_collision_m: the benchmark's collision distance (episode.collision_distance_m).
  std::string score_objective = "regression";
  double score_collision_m = 0.25;
};

// The `cost` section; throws saga::Error naming the key for unknown keys or bad values.
CostWeights read_cost_weights(const Config& config);

struct TrajectoryCost {
  // Unweighted terms; goal_lateral is the end's distance from the goal line (m).
  double smoothness = 0, acceleration = 0, safety = 0, goal = 0, goal_lateral = 0, barrier = 0, total = 0;
};

// The terms that need obstacle distances, unweighted, from one pass over the samples.
struct ObstacleTerms {
  double safety = 0, barrier = 0;
  double weighted(const CostWeights& w) const { return w.safety * safety + w.barrier * barrier; }
};

// `body` is a body-frame quintic from the vehicle (p(0) = 0); the vehicle is at `position` with
// attitude `R_wb`; `distance` answers the signed obstacle distance at a world point (the virtual
// ceiling, when set, is applied on top of it).
TrajectoryCost trajectory_cost(const Quintic& body, const Vec3& goal_body, const Mat3& R_wb, const Vec3& position,
                               const CostWeights& w, const std::function<double(const Vec3&)>& distance);

// Its two parts: the terms that need no obstacle distance (safety = barrier = 0, total without
// them), which bound J from below since those terms are >= 0, and the obstacle terms.
TrajectoryCost motion_cost(const Quintic& body, const Vec3& goal_body, const CostWeights& w);
ObstacleTerms obstacle_terms(const Quintic& body, const Mat3& R_wb, const Vec3& position, const CostWeights& w,
                             const std::function<double(const Vec3&)>& distance);
// The safety term alone (unweighted).
double safety_cost(const Quintic& body, const Mat3& R_wb, const Vec3& position, const CostWeights& w,
                   const std::function<double(const Vec3&)>& distance);

}  // namespace saga
