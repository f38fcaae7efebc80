#pragma once
// The differentiable trajectory cost of the paper's Training Objective, batched in LibTorch:
//   J = w_s * smoothness + w_c * safety + w_g * (goal + w_l * lateral) + w_a * acceleration  (per anchor)
//       [+ w_b * barrier, this project's, off by default: saga/core/trajectory_cost.hpp]
//   L_traj = mean J,  L_score = SmoothL1(score, J detached),  L = w_traj L_traj + w_score L_score
//   [+ w_rank * mean_b CE(softmax(-J_b / tau), softmax(-score_b / tau)), this project's, off by default]
// with the term definitions and default weights of YOPO (docs/reference.md). Everything is in the
// body frame of the sample, whose trajectory starts at the origin.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/trajectory_cost.hpp"
#include "saga/world/esdf.hpp"

namespace saga::train {

using saga::CostWeights;  // saga/core/trajectory_cost.hpp: one definition of the weights
using saga::read_cost_weights;

// ESDFs of several maps in one flat tensor for batched, differentiable trilinear sampling.
class EsdfBank {
 public:
  // `fused`: sample() by one loop with its gradient (the default); false: by LibTorch's operations
  // (sample_reference), as the first trainer did, bit for bit.
  explicit EsdfBank(const std::vector<world::EsdfGrid>& grids, bool fused = true);
  // The maps of `first` followed by those of `second` (map index first.size() + k is second's k),
  // sampled as `first` samples.
  EsdfBank(const EsdfBank& first, const EsdfBank& second);
  // points [B, M, 3] world frame, map index [B] (int64) -> distances [B, M], differentiable in
  // the points. Outside a grid the point is clamped onto it (as EsdfGrid::sample).
  torch::Tensor sample(const torch::Tensor& points, const torch::Tensor& map_index) const;
  // The same value by LibTorch operations (8 gathers and their weights, autograd through them):
  // the reference the fused sample() is tested against.
  torch::Tensor sample_reference(const torch::Tensor& points, const torch::Tensor& map_index) const;
  int size() const { return static_cast<int>(origins_.size(0)); }

 private:
  friend struct EsdfSampleFunction;
  torch::Tensor values_;   // all grids, flattened, concatenated
  torch::Tensor offsets_;  // [maps] start of each grid in values_
  torch::Tensor origins_;  // [maps, 3]
  torch::Tensor dims_;     // [maps, 3] (int64)
  torch::Tensor resolution_;  // [maps]
  bool fused_ = true;
};

struct TerminalStates {
  torch::Tensor position, velocity, acceleration;  // [B, N, 3] body frame
};

// Batched geometric decoding, identical to saga::decode_anchor.
TerminalStates decode_batch(const torch::Tensor& u, const LatticeConfig& lattice, const MotionLimits& limits);

// Quintic coefficients [B, N, 3, 6] (increasing powers) from the start state (p = 0, v0, a0:
// [B, 3]) to the terminal states, over T seconds; identical to saga::quintic_axis.
torch::Tensor quintic_coefficients(const torch::Tensor& v0, const torch::Tensor& a0, const TerminalStates& end,
                                   double T);

// Exact integrals over [0, T] of |d^order/dt^order q|^2 summed over axes: [B, N].
torch::Tensor squared_derivative_integral(const torch::Tensor& coeffs, double T, int order);

struct CostInputs {
  torch::Tensor velocity;      // [B, 3] body frame
  torch::Tensor acceleration;  // [B, 3]
  torch::Tensor goal;          // [B, 3] body frame goal vector
  torch::Tensor R_wb;          // [B, 3, 3] world-from-body
  torch::Tensor position;      // [B, 3] vehicle position, world
  torch::Tensor map_index;     // [B] int64
};

struct CostTerms {
  torch::Tensor smoothness, acceleration, safety, goal, goal_lateral, barrier;  // [B, N], unweighted
  torch::Tensor total;                                   // [B, N], weighted sum J
};

CostTerms trajectory_cost(const TerminalStates& end, const CostInputs& in, const EsdfBank& esdf,
                          const LatticeConfig& lattice, const MotionLimits& limits, const CostWeights& w);

struct LossTerms {
  torch::Tensor loss, traj, score, ranking;        // scalars (ranking 0 when off)
  torch::Tensor smoothness, acceleration, safety, goal;  // scalars: batch means of the terms
  torch::Tensor cost;                              // [B, N] J of every candidate, detached
};

// The offline measure of the score head: how well the lowest predicted score (the paper's
// selection) chooses among each sample's candidates, judged by their true J and, where their
// clearance was checked (candidate_clearance), by whether they keep the vehicle off the obstacles.
struct RankingCounts {
  std::int64_t samples = 0;
  std::int64_t top1 = 0;     // the choice has the lowest J
  std::int64_t top3 = 0;     // the choice is among the 3 lowest J
  double regret_sum = 0.0;   // sum of J(choice) - min J
  std::int64_t checked = 0;           // samples whose candidates' clearance was checked
  std::int64_t safe_available = 0;    // of those, samples with at least one safe candidate
  std::int64_t safe_choice = 0;       // of those, the choice is safe
  std::int64_t collision_choice = 0;  // of those, the choice is not (a safe one existed)
  std::int64_t best_j_unsafe = 0;     // checked samples with a safe candidate whose lowest-J candidate is not safe
  RankingCounts& operator+=(const RankingCounts& o);
  double top1_rate() const { return samples > 0 ? static_cast<double>(top1) / samples : 0.0; }
  double top3_rate() const { return samples > 0 ? static_cast<double>(top3) / samples : 0.0; }
  double mean_regret() const { return samples > 0 ? regret_sum / samples : 0.0; }
  // Safe-choice rate: of the samples where a safe candidate exists, how often the choice is one.
  double safe_choice_rate() const { return safe_available > 0 ? static_cast<double>(safe_choice) / safe_available : 0.0; }
  // Collision-choice rate: of all checked samples, how often the choice is unsafe while a safe one exists.
  double collision_choice_rate() const { return checked > 0 ? static_cast<double>(collision_choice) / checked : 0.0; }
  // Of all checked samples, how often the lowest true J is itself unsafe while a safe candidate
  // exists: the collision choice of a perfect J regressor (what the paper's score objective aims at).
  double best_j_unsafe_rate() const { return checked > 0 ? static_cast<double>(best_j_unsafe) / checked : 0.0; }
};
// score, cost: [B, N]. Ties in J count in the choice's favour (its rank is the number of
// candidates with strictly lower J). With `clearance` ([B, N], candidate_clearance), a candidate
// is safe when its clearance exceeds `collision_m` (episode.collision_distance_m: a flight ends
// in a collision within it).
RankingCounts ranking_counts(const torch::Tensor& score, const torch::Tensor& cost,
                             const torch::Tensor& clearance = {}, double collision_m = 0.25);

// The smallest true ESDF distance along each candidate, at `samples` instants t = T k / samples,
// k = 1..samples (and the start), in the world: [B, N], no gradient. The safety term samples 30
// instants; the measure samples more, so that a pass between two of them is not missed.
constexpr int kClearanceSamples = 120;
torch::Tensor candidate_clearance(const torch::Tensor& u, const CostInputs& in, const EsdfBank& esdf,
                                  const LatticeConfig& lattice, const MotionLimits& limits,
                                  int samples = kClearanceSamples);

// YOPO's later score target (cost.score_objective = collision_first): per sample the candidate of
// lowest J + (max J + 1) x [clearance <= collision_m], the best collision-free one where one exists
// (the best of all where none does): [B] indices, no gradient.
torch::Tensor collision_first_target(const torch::Tensor& cost, const torch::Tensor& clearance, double collision_m);
// The top-1 cross-entropy of softmax(-score) toward that target, the batch mean (lowest score wins).
torch::Tensor collision_first_loss(const torch::Tensor& score, const torch::Tensor& cost, const torch::Tensor& clearance,
                                   double collision_m);

// L = w_traj mean J + w_score times the score objective (cost.score_objective: the paper's
// SmoothL1(score, J), the collision-first cross-entropy, or both) [+ w_rank ranking].
LossTerms planner_loss(const torch::Tensor& u, const torch::Tensor& score, const CostInputs& in,
                       const EsdfBank& esdf, const LatticeConfig& lattice, const MotionLimits& limits,
                       const CostWeights& w);

}  // namespace saga::train
