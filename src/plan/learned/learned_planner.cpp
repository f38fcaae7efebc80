#include "saga/plan/learned/learned_planner.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "saga/core/error.hpp"
#include "saga/core/stopwatch.hpp"
#include "saga/model/convert.hpp"
#include "saga/model/model_file.hpp"

namespace saga::plan {

LearnedPlanner::LearnedPlanner(model::PlannerNet net, const LearnedPlannerOptions& options)
    : net_(*net), options_(options) {
  const auto& mc = net_.config();
  decoding_ = LatticeDecoding::at_speed(mc.lattice, mc.limits, options_.speed_mps, mc.max_depth_m, mc.goal_scale_m,
                                        mc.input_width, mc.input_height);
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
  std::array<float, 9> obs;
  network_inputs(r, decoding_, depth_buffer_.data_ptr<float>(), obs);
  model::InferenceOutput out;
  {
    const int saved = torch::get_num_threads();
    if (options_.threads > 0 && saved != options_.threads) torch::set_num_threads(options_.threads);
    out = net_.run(depth_buffer_, obs.data());
    if (options_.threads > 0 && saved != options_.threads) torch::set_num_threads(saved);
  }
  PlanResult result = lattice_answer(decoding_, out.u, out.score, r);
  result.latency_ms = ms_since(t0);
  return result;
}

}  // namespace saga::plan
