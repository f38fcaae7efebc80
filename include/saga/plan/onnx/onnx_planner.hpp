#pragma once
// A network exported by saga export (docs/deployment.md) as a planner: the ONNX graph run by
// OpenCV's DNN module, its inputs and outputs read and decoded as the LibTorch planner does
// (saga/plan/lattice_answer.hpp). No LibTorch: what a vehicle without it, or an ARM board,
// flies. The planner name `onnx:FILE` (saga eval, saga demo, the ROS node) makes one.
#include <memory>
#include <string>
#include <vector>

#include "saga/model/model_config.hpp"
#include "saga/plan/lattice_answer.hpp"
#include "saga/plan/planner.hpp"

namespace saga::plan {

struct OnnxPlannerOptions {
  double speed_mps = 0.0;  // flight speed; 0 = the model's training speed
  int threads = 1;         // OpenCV's threads (a process-wide setting); 0 leaves it as it is
};

class OnnxPlanner final : public Planner {
 public:
  // Loads an ONNX file written by saga export. Throws saga::Error naming the file and what is
  // wrong: missing, not ONNX, without saga's metadata (the model configuration), a graph OpenCV
  // cannot import, or inputs and outputs other than depth, observation -> refinement, score.
  static std::unique_ptr<OnnxPlanner> from_file(const std::string& path, const OnnxPlannerOptions& options = {});
  ~OnnxPlanner() override;

  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override;  // "onnx:" and the architecture, e.g. "onnx:saga"

  // One sample through the graph: depth [1, 1, H, W] in [0, 1], obs [9] -> u [N][9], score [N].
  void forward(const float* depth, const float* obs, std::vector<float>& u, std::vector<float>& score);
  const model::ModelConfig& model_config() const { return config_; }
  const MotionLimits& training_limits() const { return config_.limits; }
  const MotionLimits& limits() const { return decoding_.limits; }  // at the flight speed
  double horizon() const { return decoding_.horizon_s; }
  const LatticeDecoding& decoding() const { return decoding_; }

 private:
  struct Graph;
  OnnxPlanner(std::unique_ptr<Graph> graph, model::ModelConfig config, const OnnxPlannerOptions& options);
  std::unique_ptr<Graph> graph_;
  model::ModelConfig config_;
  LatticeDecoding decoding_;
  std::vector<float> depth_, u_, score_;
};

}  // namespace saga::plan
