#pragma once
// The dense kernel of the inference form's heads (saga/model/inference.hpp): a linear layer over a
// few rows (the 15 anchor tokens of one image, or 15 B of a batch) with its weights packed once.
//
// Why not at::linear: at batch 1 the head's GEMMs are 15 x 128..256 x 256..768. OpenBLAS packs
// the weight matrix again on every call, and each LibTorch op costs a dispatch and an allocation;
// frozen TorchScript's SAGA head measured 380 us for 4.6 M multiply-adds (12 G MAC/s) against
// 250 us for the 15.4 M of the backbone. Here the weights are stored once in panels of 16 output
// columns, [panel][in][16], so that a row block of up to 15 rows keeps its 15 x 16 accumulators in
// registers and streams one 64-byte weight row per input: one load and 15 broadcast FMAs per step.
// The instruction set is chosen at run time (AVX-512F, AVX2 + FMA, or portable C++).
#include <string>
#include <vector>

namespace saga::model::kernels {

enum class Isa { kScalar, kAvx2, kAvx512 };
std::string to_string(Isa isa);  // "scalar", "avx2", "avx512"
Isa best_isa();                  // the widest this CPU (and build) runs
bool supported(Isa isa);

// y[m][n] = bias[n] + sum_k x[m][k] W[n][k], W as torch::nn::Linear stores it ([out][in]).
class PackedLinear {
 public:
  PackedLinear() = default;
  // weight: out x in, row-major; bias: out values or nullptr (zero).
  PackedLinear(const float* weight, const float* bias, int out, int in);

  // rows x in (row stride ldx) -> rows x out (row stride ldy); relu: max(y, 0).
  void run(const float* x, int rows, int ldx, float* y, int ldy, bool relu, Isa isa) const;
  int in() const { return in_; }
  int out() const { return out_; }
  // Multiply-accumulates of one row.
  long macs_per_row() const { return static_cast<long>(in_) * out_; }

 private:
  int in_ = 0, out_ = 0, panels_ = 0;
  std::vector<float> packed_;  // [panel][in][16], columns past out_ zero
  std::vector<float> bias_;    // panels_ * 16
  std::vector<float> weight_;  // [out][in], for the portable path
};

}  // namespace saga::model::kernels
