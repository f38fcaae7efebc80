#include "saga/plan/learned/learned_planner.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "saga/core/error.hpp"
#include "saga/core/stopwatch.hpp"
#include "saga/model/convert.hpp"
#include "saga/model/model_file.hpp"
#include "saga/plan/speed_scale.hpp"

namespace saga::plan {

LearnedPlanner::LearnedPlanner(model::PlannerNet net, const LearnedPlannerOptions& options)
    : net_(*net), options_(options), lattice_(net_.config().lattice) {
  const auto& mc = net_.config();
  const SpeedScale scale = SpeedScale::of(mc.limits, options_.speed_mps);
  limits_ = scale.limits;
  horizon_s_ = horizon_s(mc.lattice, mc.limits) / scale.ratio;
  // The network sees the state normalised at the training speed: scaled back by the ratio the
  // limits carry.
  state_ratio_ = limits_.max_speed_mps / mc.limits.max_speed_mps;
  depth_buffer_ = torch::empty({1, 1, mc.input_height, mc.input_width}, torch::kFloat32);
}

std::unique_ptr<LearnedPlanner> LearnedPlanner::from_file(const std::string& path, const LearnedPlannerOptions& o) {
  // The hint names the architecture the file is named after (models/yopo.pt: --arch yopo).
  std::string arch = std::filesystem::path(path).stem().string();
  if (arch != "saga-noppe" && arch != "yopo") arch = "saga";
  auto loaded = model::load_model(path, "saga train --arch " + arch + " --out RUN (then --model RUN/model.pt)");
  return std::make_unique<LearnedPlanner>(loaded.net, o);
}

std::string LearnedPlanner::name() const { return model::to_string(net_.config().arch); }

PlanResult LearnedPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& mc = net_.config();
  validate(r, mc.input_width, mc.input_height);
  const world::DepthImage& d = *r.depth;
  const double ratio = state_ratio_;
  const Observation o = normalize_observation(r.velocity_body / ratio, r.accel_body / (ratio * ratio), r.goal_body,
                                              mc.limits, mc.goal_scale_m);
  float obs[9];
  for (int i = 0; i < 9; ++i) obs[i] = static_cast<float>(o[i]);
  model::depth_into_tensor(d.depth.data(), d.width, d.height, mc.max_depth_m, depth_buffer_.data_ptr<float>());
  model::InferenceOutput out;
  {
    const int saved = torch::get_num_threads();
    if (options_.threads > 0 && saved != options_.threads) torch::set_num_threads(options_.threads);
    out = net_.run(depth_buffer_, obs);
    if (options_.threads > 0 && saved != options_.threads) torch::set_num_threads(saved);
  }
  const int n = lattice_.size();
  decoded_.resize(static_cast<size_t>(n) * 10);
  double* up = decoded_.data();
  double* sp = up + 9 * n;
  for (int i = 0; i < 9 * n; ++i) up[i] = out.u[i];
  for (int i = 0; i < n; ++i) sp[i] = out.score[i];
  PlanResult result;
  // A network with NaN weights, or a state far outside its training, outputs NaN or inf: the
  // planner failed, which is neither a scene without a way nor a path to fly.
  const auto finite = [](const double* p, int64_t count) {
    for (int64_t i = 0; i < count; ++i)
      if (!std::isfinite(p[i])) return false;
    return true;
  };
  if (!finite(up, 9 * n) || !finite(sp, n)) {
    result.status = PlanStatus::kPlannerError;
    result.error = "the network's output is not finite (NaN or inf)";
    result.latency_ms = ms_since(t0);
    return result;
  }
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
  result.latency_ms = ms_since(t0);
  return result;
}

}  // namespace saga::plan
