// Training speed: what a sample costs to make, a map's ESDF, and the training step of saga train
// (forward, cost, backward, clipping, AdamW). Run:
//   build/perf/bench_train --benchmark_filter='BM_TrainStep/0/1/' --benchmark_repetitions=3
// (perf/compare_train.sh sets it beside the PyTorch twin's step; docs/performance.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include <torch/csrc/autograd/profiler_legacy.h>

#include "saga/core/allocator.hpp"
#include "saga/model/networks.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/map_bank.hpp"
#include "saga/train/optimizer.hpp"
#include "saga/train/precision.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"

namespace {

using namespace saga;

// What a training sample costs on the map bank's 60 x 60 m maps (saga/train/map_bank.hpp), to
// choose between rendering it as the step asks (arg 0: a pose by rejection and its depth) and
// reading it from a dataset on disk (arg 1: decoding its 16-bit PNG); and what a map's ESDF costs.
void BM_TrainingSample(benchmark::State& state) {
  const train::MapBank bank(train::BankConfig{}, train::DatasetConfig{}, world::CameraConfig{}, 0);
  const train::DatasetConfig& maps = bank.train_maps();
  const world::GeometricWorld w(train::make_map(maps, bank.train_plan(0)));
  const world::DepthCamera camera;
  world::DepthImage image;
  Rng rng(1);
  std::vector<std::string> pngs;
  for (int k = 0; k < 64; ++k) {
    camera.render_into(w, train::draw_training_pose(maps, w.spec(), w, rng, "bench"), image);
    pngs.push_back(world::encode_depth_png_mm(image, maps.png_compression));
  }
  std::size_t k = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      camera.render_into(w, train::draw_training_pose(maps, w.spec(), w, rng, "bench"), image);
      benchmark::DoNotOptimize(image.depth.data());
    } else {
      const std::string& png = pngs[k++ % pngs.size()];
      benchmark::DoNotOptimize(world::decode_depth_png_mm(png.data(), png.size(), "bench"));
    }
  }
  state.SetLabel(state.range(0) == 0 ? "render" : "decode");
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainingSample)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_BankMapEsdf(benchmark::State& state) {
  const train::MapBank bank(train::BankConfig{}, train::DatasetConfig{}, world::CameraConfig{}, 0);
  int k = 0;
  for (auto _ : state) {
    const world::GeometricWorld w(train::make_map(bank.train_maps(), bank.train_plan(k++)));
    benchmark::DoNotOptimize(train::build_training_esdf(bank.train_maps(), w));
  }
}
BENCHMARK(BM_BankMapEsdf)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(4);

// The training step of saga train: forward, the cost, backward, gradient clipping and AdamW.
// Args: architecture, allocator (1: tuned), optimiser (1: fused, saga/train/optimizer.hpp;
// 0: LibTorch's clip_grad_norm_ and AdamW::step, the first form of the step), precision (0: fp32,
// 1: bf16, train.precision: skipped on a CPU without bfloat16 instructions), batch norm + ReLU
// (1: fused, train.fused_norm; 0: LibTorch's; 2: LibTorch's on oneDNN's blocked layout,
// train.blocked_layout, float32 only).
void BM_TrainStep(benchmark::State& state) {
  const auto precision = state.range(3) == 1 ? train::Precision::kBf16 : train::Precision::kFp32;
  if (precision == train::Precision::kBf16 && train::cpu_bf16_instructions().empty()) {
    state.SkipWithError("bf16: this CPU has no AVX512_BF16 or AMX-BF16");
    return;
  }
  if (state.range(1) == 1) keep_freed_memory();
  const bool fused = state.range(2) == 1, fused_norm = state.range(4) == 1, blocked = state.range(4) == 2;
  // LibTorch's threads: every core, or SAGA_BENCH_THREADS (to set the step beside saga train's
  // train.threads, which on 2 cores leaves one to the batch loader).
  const char* threads_env = std::getenv("SAGA_BENCH_THREADS");
  torch::set_num_threads(threads_env ? std::max(1, std::atoi(threads_env))
                                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  model::ModelConfig c;
  c.arch = state.range(0) == 0 ? model::Arch::kSaga : state.range(0) == 1 ? model::Arch::kSagaNoPpe : model::Arch::kYopo;
  auto net = model::make_network(c);
  net->train();
  net->set_fused_norm(fused_norm);
  net->set_blocked_layout(blocked);
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1.5e-4));
  std::unique_ptr<train::Bf16Step> low;  // bf16: the trainer's bfloat16 copy of the network
  if (precision == train::Precision::kBf16) low = std::make_unique<train::Bf16Step>(net, c, false, fused_norm);
  static const std::vector<world::EsdfGrid> grids = [] {
    world::PillarsConfig pc;
    pc.x_min = -10, pc.x_max = 10, pc.y_min = -10, pc.y_max = 10, pc.start_x = -8, pc.goal_x = 8;
    pc.start_goal_y_range = 2;
    world::EsdfConfig ec;
    ec.resolution_m = 0.2;
    return std::vector<world::EsdfGrid>{world::EsdfGrid::build(world::GeometricWorld(world::generate_pillars(pc, 1)), ec)};
  }();
  const train::EsdfBank bank(grids);
  const int B = 16;
  const auto depth = torch::rand({B, 1, 96, 160}), obs = torch::rand({B, 9}) - 0.5;
  train::CostInputs in;
  in.velocity = torch::rand({B, 3});
  in.acceleration = torch::rand({B, 3});
  in.goal = torch::rand({B, 3}) * 10 + 1;
  in.R_wb = torch::eye(3).expand({B, 3, 3}).contiguous();
  in.position = torch::rand({B, 3}) * 4;
  in.map_index = torch::zeros({B}, torch::kInt64);
  // The step's profile: wall time of each part, per step (ms), beside the total.
  using Clock = std::chrono::steady_clock;
  double t_forward = 0, t_cost = 0, t_backward = 0, t_step = 0;
  const auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  // SAGA_BENCH_PROFILE=FILE: LibTorch's profiler over the timed steps, a Chrome trace of every op.
  std::unique_ptr<torch::autograd::profiler::RecordProfile> profile;
  if (const char* f = std::getenv("SAGA_BENCH_PROFILE"); f && *f)
    profile = std::make_unique<torch::autograd::profiler::RecordProfile>(std::string(f));
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const model::NetOutput out = low ? low->forward(depth, obs) : net->forward(depth, obs);
    const auto t1 = Clock::now();
    const auto l = train::planner_loss(out.u, out.score, in, bank, c.lattice, c.limits, {});
    const auto t2 = Clock::now();
    opt.zero_grad();
    l.loss.backward();
    if (low) low->to_master();
    const auto t3 = Clock::now();
    if (fused) {
      train::fused_adamw_step(opt, 5.0);
    } else {  // the trainer's step before the fused one
      torch::nn::utils::clip_grad_norm_(net->parameters(), 5.0);
      opt.step();
    }
    const auto t4 = Clock::now();
    t_forward += ms(t0, t1);
    t_cost += ms(t1, t2);
    t_backward += ms(t2, t3);
    t_step += ms(t3, t4);
  }
  const double n = std::max<double>(1.0, static_cast<double>(state.iterations()));
  state.counters["forward_ms"] = t_forward / n;
  state.counters["cost_ms"] = t_cost / n;
  state.counters["backward_ms"] = t_backward / n;
  state.counters["adamw_ms"] = t_step / n;
  state.SetLabel(model::to_string(c.arch) + (state.range(1) ? " tuned allocator" : " glibc defaults") +
                 (fused ? ", fused AdamW" : ", LibTorch AdamW") + ", " + train::to_string(precision) +
                 (fused_norm ? ", fused norm" : "") + (blocked ? ", blocked layout" : ""));
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * B,
                                                       benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainStep)
    ->Args({0, 0, 0, 0, 0})->Args({1, 0, 0, 0, 0})->Args({2, 0, 0, 0, 0})
    ->Args({0, 1, 0, 0, 0})->Args({1, 1, 0, 0, 0})->Args({2, 1, 0, 0, 0})
    ->Args({0, 1, 1, 0, 0})->Args({1, 1, 1, 0, 0})->Args({2, 1, 1, 0, 0})
    ->Args({0, 1, 1, 1, 0})->Args({1, 1, 1, 1, 0})->Args({2, 1, 1, 1, 0})
    ->Args({0, 1, 1, 0, 1})->Args({1, 1, 1, 0, 1})->Args({2, 1, 1, 0, 1})
    ->Args({0, 1, 1, 1, 1})->Args({1, 1, 1, 1, 1})->Args({2, 1, 1, 1, 1})
    ->Args({0, 1, 1, 0, 2})->Args({1, 1, 1, 0, 2})->Args({2, 1, 1, 0, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
