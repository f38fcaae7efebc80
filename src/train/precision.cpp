// train.precision (saga/train/precision.hpp): the CPU's bfloat16 instructions and the bfloat16
// copy of the network a bf16 training step runs.
#include "saga/train/precision.hpp"


#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#endif

#include <set>

#include "saga/core/error.hpp"
#include "saga/model/batch_norm.hpp"

namespace saga::train {

Precision parse_precision(const std::string& name) {
  if (name == "fp32") return Precision::kFp32;
  if (name == "bf16") return Precision::kBf16;
  throw error("train.precision must be fp32 or bf16, got '", name, "'");
}

const char* to_string(Precision p) { return p == Precision::kBf16 ? "bf16" : "fp32"; }

std::string cpu_bf16_instructions() {
#if defined(__x86_64__) || defined(__i386__)
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 27))) return "";  // no OSXSAVE: no XGETBV
  unsigned lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  const unsigned long long xcr0 = (static_cast<unsigned long long>(hi) << 32) | lo;
  const bool zmm = (xcr0 & 0xE6) == 0xE6;                   // SSE, AVX and the three AVX-512 states
  const bool tiles = (xcr0 & (3ull << 17)) == (3ull << 17);  // AMX's tile configuration and data
  if (__get_cpuid_max(0, nullptr) < 7) return "";
  std::string found;
  unsigned a7 = 0, b7 = 0, c7 = 0, d7 = 0;
  __cpuid_count(7, 0, a7, b7, c7, d7);
  const bool avx512f = (b7 & (1u << 16)) != 0;
  unsigned a71 = 0, b71 = 0, c71 = 0, d71 = 0;
  if (a7 >= 1) __cpuid_count(7, 1, a71, b71, c71, d71);
  if (zmm && avx512f && (a71 & (1u << 5))) found = "AVX512_BF16";
  if (tiles && (d7 & (1u << 22))) found += found.empty() ? "AMX-BF16" : " + AMX-BF16";
  return found;
#else
  return "";
#endif
}

void require_precision(Precision p, const std::string& instructions) {
  if (p == Precision::kBf16 && instructions.empty())
    throw error("train.precision: bf16 needs a CPU with AVX512_BF16 or AMX-BF16 instructions, and this one has "
                "neither (without them bfloat16 is emulated, slower than fp32): use train.precision: fp32");
}

Bf16Step::Bf16Step(const model::PlannerNet& master, const model::ModelConfig& config, bool legacy_tokens,
                   bool fused_norm)
    : master_(master), low_(model::make_network(config)) {
  low_->to(torch::kBFloat16);
  // The batch norms stay fp32 in the copy (LibTorch's CPU batch norm takes a bfloat16 input
  // beside float32 parameters and statistics): their statistics are updated in fp32, as the
  // master's would be. Buffers that are not floating point (the batch counter) keep their type.
  std::set<std::string> norm_buffers;
  for (const auto& m : low_->named_modules()) {
    auto* bn = m.value()->as<model::BatchNormImpl>();
    if (bn == nullptr) continue;
    for (const auto& p : bn->named_parameters(/*recurse=*/false)) p.value().set_data(p.value().to(torch::kFloat));
    for (const auto& b : bn->named_buffers(/*recurse=*/false)) {
      b.value().set_data(b.value().to(master_->named_buffers()[m.key() + "." + b.key()].scalar_type()));
      norm_buffers.insert(m.key() + "." + b.key());
    }
  }
  low_->set_legacy_tokens(legacy_tokens);
  low_->set_fused_norm(fused_norm);
  low_->train(master_->is_training());
  for (const auto& p : master_->named_parameters()) {
    master_params_.push_back(p.value());
    low_params_.push_back(low_->named_parameters()[p.key()]);
  }
  for (const auto& b : master_->named_buffers()) {
    torch::Tensor low = low_->named_buffers()[b.key()];
    if (!b.value().is_floating_point()) low.set_data(b.value().clone());
    master_buffers_.push_back(b.value());
    low_buffers_.push_back(low);
    // What the forward writes (the batch norms' statistics and counters) goes back to the master;
    // the constant tables (anchor angles, rotations) do not: their fp32 values stay the master's.
    written_.push_back(norm_buffers.count(b.key()) > 0);
  }
}

model::NetOutput Bf16Step::forward(const torch::Tensor& depth, const torch::Tensor& obs) {
  {
    torch::NoGradGuard no_grad;
    for (size_t i = 0; i < low_params_.size(); ++i) low_params_[i].copy_(master_params_[i]);
    for (size_t i = 0; i < low_buffers_.size(); ++i) low_buffers_[i].copy_(master_buffers_[i]);
    for (auto& p : low_params_) p.mutable_grad() = torch::Tensor();
  }
  low_->train(master_->is_training());
  model::NetOutput out = low_->forward(depth.to(torch::kBFloat16), obs.to(torch::kBFloat16));
  out.u = out.u.to(torch::kFloat);
  out.score = out.score.to(torch::kFloat);
  return out;
}

void Bf16Step::to_master() {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < low_params_.size(); ++i) {
    const torch::Tensor& g = low_params_[i].grad();
    if (!g.defined()) continue;
    torch::Tensor& m = master_params_[i].mutable_grad();
    if (m.defined()) m.copy_(g);
    else m = g.to(torch::kFloat);
  }
  for (size_t i = 0; i < low_buffers_.size(); ++i)
    if (written_[i]) master_buffers_[i].copy_(low_buffers_[i]);
}

}  // namespace saga::train
