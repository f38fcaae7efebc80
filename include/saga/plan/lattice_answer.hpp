#pragma once
// What every lattice network hands a planner, and what the planner answers with it: the inputs
// (the depth frame normalised, the body-frame state and goal as the network's observation) and
// the result (each anchor's refinement decoded into a terminal state, its score, the lowest
// chosen, every candidate a quintic). One implementation for the LibTorch planner
// (saga/plan/learned/learned_planner.hpp) and the ONNX one (saga/plan/onnx/onnx_planner.hpp), so
// that an exported network plans exactly as the original given the same outputs.
#include <array>
#include <vector>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/decode.hpp"
#include "saga/plan/request.hpp"
#include "saga/plan/result.hpp"

namespace saga::plan {

// How a network reads its inputs and decodes its outputs (from its model configuration), and the
// flight's limits: at a speed other than the training speed YOPO's time scaling applies (the
// state scaled back by `state_ratio` for the network, the outputs decoded at `limits`).
struct LatticeDecoding {
  LatticeConfig lattice;
  AnchorLattice anchors;         // of `lattice`
  MotionLimits training_limits;  // the network's normalisation
  MotionLimits limits;           // at the flight speed
  double horizon_s = 0.0;        // every candidate's duration
  double state_ratio = 1.0;      // flight speed / training speed
  double max_depth_m = 20.0;
  double goal_scale_m = 10.0;
  int input_width = 160, input_height = 96;

  // For a network trained at `training_limits` flown at `speed_mps` (0: the training speed).
  static LatticeDecoding at_speed(const LatticeConfig& lattice, const MotionLimits& training_limits, double speed_mps,
                                  double max_depth_m, double goal_scale_m, int input_width, int input_height);
};

// Validates the request (saga/plan/request.hpp) and writes the network's inputs: `depth` the
// width x height image in [0, 1], `obs` the 9 normalised observation values.
void network_inputs(const PlanRequest& request, const LatticeDecoding& d, float* depth, std::array<float, 9>& obs);

// The answer from one sample's outputs: u [anchors][9] in [-1, 1] and score [anchors] (lower is
// better). Non-finite outputs make a kPlannerError; no finite score kNoFeasibleCandidate.
PlanResult lattice_answer(const LatticeDecoding& d, const float* u, const float* score, const PlanRequest& request);

}  // namespace saga::plan
