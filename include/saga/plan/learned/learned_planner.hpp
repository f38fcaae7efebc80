#pragma once
// SAGA, SAGA w/o PPE and YOPO as planners: depth + body-frame state + goal -> 15 candidates,
// the lowest predicted score wins and becomes a quintic. Speeds other than the training speed
// use YOPO's time scaling (docs/reference.md) (v_max *= r, a_max *= r^2, T /= r). The network runs in its
// inference form (saga/model/inference.hpp), made from the trainable one at construction.
#include <memory>
#include <string>
#include <vector>

#include "saga/model/inference.hpp"
#include "saga/model/networks.hpp"
#include "saga/plan/lattice_answer.hpp"
#include "saga/plan/planner.hpp"

namespace saga::plan {

struct LearnedPlannerOptions {
  double speed_mps = 0.0;  // flight speed; 0 = the model's training speed
  int threads = 1;         // intra-op threads for inference
};

class LearnedPlanner final : public Planner {
 public:
  // Snapshots net's weights: training net further does not change this planner.
  LearnedPlanner(model::PlannerNet net, const LearnedPlannerOptions& options = {});
  // Loads a model file; a missing file's message names the command that makes one.
  static std::unique_ptr<LearnedPlanner> from_file(const std::string& path, const LearnedPlannerOptions& options = {});

  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override;

  const model::ModelConfig& model_config() const { return net_.config(); }
  const MotionLimits& limits() const { return decoding_.limits; }  // at the flight speed
  const MotionLimits& training_limits() const { return net_.config().limits; }
  double horizon() const { return decoding_.horizon_s; }

 private:
  model::InferenceNet net_;
  LearnedPlannerOptions options_;
  LatticeDecoding decoding_;  // inputs and outputs (saga/plan/lattice_answer.hpp)
  torch::Tensor depth_buffer_;
};

}  // namespace saga::plan
