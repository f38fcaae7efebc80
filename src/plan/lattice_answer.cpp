#include "saga/plan/lattice_answer.hpp"

#include <cmath>

#include "saga/core/quintic.hpp"
#include "saga/plan/speed_scale.hpp"

namespace saga::plan {

LatticeDecoding LatticeDecoding::at_speed(const LatticeConfig& lattice, const MotionLimits& training_limits,
                                          double speed_mps, double max_depth_m, double goal_scale_m, int input_width,
                                          int input_height) {
  LatticeDecoding d;
  d.lattice = lattice;
  d.anchors = AnchorLattice(lattice);
  d.training_limits = training_limits;
  const SpeedScale scale = SpeedScale::of(training_limits, speed_mps);
  d.limits = scale.limits;
  d.horizon_s = saga::horizon_s(lattice, training_limits) / scale.ratio;
  // The network sees the state normalised at the training speed: scaled back by the ratio the
  // limits carry.
  d.state_ratio = d.limits.max_speed_mps / training_limits.max_speed_mps;
  d.max_depth_m = max_depth_m;
  d.goal_scale_m = goal_scale_m;
  d.input_width = input_width;
  d.input_height = input_height;
  return d;
}

void network_inputs(const PlanRequest& r, const LatticeDecoding& d, float* depth, std::array<float, 9>& obs) {
  validate(r, d.input_width, d.input_height);
  const double ratio = d.state_ratio;
  const Observation o = normalize_observation(r.velocity_body / ratio, r.accel_body / (ratio * ratio), r.goal_body,
                                              d.training_limits, d.goal_scale_m);
  for (int i = 0; i < 9; ++i) obs[static_cast<std::size_t>(i)] = static_cast<float>(o[i]);
  normalize_depth(r.depth->depth.data(), r.depth->width, r.depth->height, d.max_depth_m, depth);
}

PlanResult lattice_answer(const LatticeDecoding& d, const float* u, const float* score, const PlanRequest& r) {
  const AnchorLattice& lattice = d.anchors;
  const int n = lattice.size();
  PlanResult result;
  // A network with NaN weights, or a state far outside its training, outputs NaN or inf: the
  // planner failed, which is neither a scene without a way nor a path to fly.
  for (int i = 0; i < 9 * n; ++i)
    if (!std::isfinite(u[i])) {
      result.status = PlanStatus::kPlannerError;
      result.error = "the network's output is not finite (NaN or inf)";
      return result;
    }
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(score[i])) {
      result.status = PlanStatus::kPlannerError;
      result.error = "the network's output is not finite (NaN or inf)";
      return result;
    }
  State start;
  start.velocity = r.velocity_body;
  start.acceleration = r.accel_body;
  result.candidates.reserve(static_cast<std::size_t>(n));
  AnchorOutput out;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 9; ++k) out[k] = u[9 * i + k];
    Candidate c;
    c.anchor = i;
    c.terminal_body = decode_anchor(lattice.anchor(i), out, d.lattice, d.limits);
    c.score = score[i];
    if (result.chosen < 0 || c.score < result.candidates[static_cast<std::size_t>(result.chosen)].score) result.chosen = i;
    result.candidates.push_back(c);
  }
  if (result.chosen < 0) {
    result.status = PlanStatus::kNoFeasibleCandidate;
    return result;
  }
  // Every candidate's quintic: cheap, and the benchmark draws the fans.
  for (auto& c : result.candidates) c.trajectory = Quintic(start, c.terminal_body, d.horizon_s);
  return result;
}

}  // namespace saga::plan
