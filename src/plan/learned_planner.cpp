#include "saga/plan/learned_planner.hpp"

#include <chrono>
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/model/convert.hpp"
#include "saga/model/model_file.hpp"

namespace saga::plan {

LearnedPlanner::LearnedPlanner(model::PlannerNet net, const LearnedPlannerOptions& options)
    : net_(std::move(net)), options_(options), lattice_(net_->config().lattice) {
  const auto& mc = net_->config();
  if (options_.speed_mps < 0.0 || !std::isfinite(options_.speed_mps))
    throw error("planner speed must be >= 0 m/s (0 = training speed), got ", options_.speed_mps);
  const double ratio = options_.speed_mps > 0.0 ? options_.speed_mps / mc.limits.max_speed_mps : 1.0;
  limits_ = mc.limits.scaled(ratio);
  horizon_s_ = horizon_s(mc.lattice, mc.limits) / ratio;
  net_->eval();
  depth_buffer_ = torch::empty({1, 1, mc.input_height, mc.input_width}, torch::kFloat32);
}

std::unique_ptr<LearnedPlanner> LearnedPlanner::from_file(const std::string& path, const LearnedPlannerOptions& o) {
  auto loaded = model::load_model(path, "saga train --arch saga --data DATASET --out RUN (then --model RUN/model.pt)");
  return std::make_unique<LearnedPlanner>(loaded.net, o);
}

std::string LearnedPlanner::name() const { return model::to_string(net_->config().arch); }

PlanResult LearnedPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& mc = net_->config();
  if (r.depth == nullptr) throw error("plan request has no depth image");
  const world::DepthImage& d = *r.depth;
  if (d.width != mc.input_width || d.height != mc.input_height ||
      d.depth.size() != static_cast<size_t>(d.width) * d.height)
    throw error("depth image is ", d.width, "x", d.height, ", the model expects ", mc.input_width, "x", mc.input_height);
  for (size_t k = 0; k < d.depth.size(); ++k) {
    const float v = d.depth[k];
    if (std::isnan(v) || v == -std::numeric_limits<float>::infinity() || v < 0.0f)
      throw error("depth pixel ", k % d.width, ",", k / d.width, " is ", v,
                  " (expected a depth >= 0 m, or +inf for no return)");
  }
  if (!r.velocity_body.allFinite() || !r.accel_body.allFinite())
    throw error("vehicle state must be finite: velocity (", r.velocity_body.transpose(), "), acceleration (",
                r.accel_body.transpose(), ")");
  if (!r.goal_body.allFinite()) throw error("goal must be finite, got (", r.goal_body.transpose(), ")");
  if (r.goal_body.norm() < 1e-3) throw error("goal is at the vehicle (", r.goal_body.norm(), " m away): nothing to plan");

  // The network sees the state normalised at the training speed: scale it back by the ratio.
  const double ratio = limits_.max_speed_mps / mc.limits.max_speed_mps;
  const Observation o = normalize_observation(r.velocity_body / ratio, r.accel_body / (ratio * ratio), r.goal_body,
                                              mc.limits, mc.goal_scale_m);
  model::depth_into_tensor(d.depth.data(), d.width, d.height, mc.max_depth_m, depth_buffer_.data_ptr<float>());
  model::NetOutput out;
  {
    torch::NoGradGuard no_grad;
    const int saved = torch::get_num_threads();
    if (options_.threads > 0 && saved != options_.threads) torch::set_num_threads(options_.threads);
    out = net_->forward(depth_buffer_, model::observation_to_tensor(o));
    if (options_.threads > 0 && saved != options_.threads) torch::set_num_threads(saved);
  }
  const auto u = out.u[0].to(torch::kFloat64).contiguous();
  const auto score = out.score[0].to(torch::kFloat64).contiguous();
  const double* up = u.data_ptr<double>();
  const double* sp = score.data_ptr<double>();
  PlanResult result;
  State start;
  start.velocity = r.velocity_body;
  start.acceleration = r.accel_body;
  result.candidates.reserve(static_cast<size_t>(lattice_.size()));
  for (int i = 0; i < lattice_.size(); ++i) {
    Candidate c;
    c.anchor = i;
    c.terminal_body = decode_anchor(lattice_.anchor(i), Eigen::Map<const AnchorOutput>(up + 9 * i), mc.lattice, limits_);
    c.score = sp[i];
    if (result.chosen < 0 || c.score < result.candidates[static_cast<size_t>(result.chosen)].score) result.chosen = i;
    result.candidates.push_back(c);
  }
  if (result.chosen < 0 || !std::isfinite(result.candidates[static_cast<size_t>(result.chosen)].score)) {
    result.status = PlanStatus::kNoFeasibleCandidate;
    result.chosen = -1;
  } else {
    // Every candidate's quintic: cheap, and the benchmark draws the fans.
    for (auto& c : result.candidates) c.trajectory = Quintic(start, c.terminal_body, horizon_s_);
  }
  result.latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace saga::plan
