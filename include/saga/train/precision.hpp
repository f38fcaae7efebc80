#pragma once
// The training step's arithmetic (train.precision): fp32, or bf16, where the forward and backward
// passes run on a bfloat16 copy of the network (oneDNN's AVX512_BF16 / AMX kernels for its
// convolutions and products, batch norm included) while the weights the optimiser updates, its
// moments, the cost and the checkpoints stay fp32 (the "master weights" of mixed precision).
// Only on CPUs that have those instructions: elsewhere bfloat16 is emulated and slower than fp32,
// so it is refused by name. Validation and inference are always fp32.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "saga/model/networks.hpp"

namespace saga::train {

enum class Precision { kFp32, kBf16 };

// "fp32" | "bf16"; anything else throws saga::Error naming the value and the choices.
Precision parse_precision(const std::string& name);
const char* to_string(Precision p);

// The bfloat16 instructions this CPU has and the OS lets a program use ("AVX512_BF16",
// "AMX-BF16", both joined by " + "), or "" where there are none (or not an x86-64 CPU).
std::string cpu_bf16_instructions();

// Throws saga::Error when `p` is bf16 and `instructions` (cpu_bf16_instructions()) is empty.
void require_precision(Precision p, const std::string& instructions);

// The bfloat16 copy of a network that a bf16 step runs: every layer in bfloat16 but the batch
// norms, which keep float32 parameters and statistics (they take the bfloat16 activations).
// forward() first loads the master's weights and statistics, runs the copy on the inputs rounded
// to bfloat16, and returns float32 outputs; after the loss's backward pass, to_master() gives the
// master the copy's gradients (in float32) and the batch norms' updated statistics; the constant
// tables (anchor angles, rotations) are never written back. The copy is a function of
// the master, so a checkpoint of the master resumes a bf16 run exactly.
class Bf16Step {
 public:
  // `legacy_tokens`: the master's set_legacy_tokens.
  Bf16Step(const model::PlannerNet& master, const model::ModelConfig& config, bool legacy_tokens = false,
           bool fused_norm = false);
  model::NetOutput forward(const torch::Tensor& depth, const torch::Tensor& obs);
  void to_master();

 private:
  model::PlannerNet master_, low_;
  std::vector<torch::Tensor> master_params_, low_params_, master_buffers_, low_buffers_;
  std::vector<bool> written_;  // buffer i is one the forward updates (batch norm's), copied back
};

}  // namespace saga::train
