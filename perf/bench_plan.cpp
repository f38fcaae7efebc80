// Planning speed of the learned planners (training's: bench_train.cpp). Run:
//   build/perf/bench_plan --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Targets (issues 3 and 21): one full planning step (depth normalisation, forward, decode,
// selection, quintics) of a shipped model at batch 1 on one thread: median <= 1.5 ms, and no
// slower than frozen TorchScript's forward alone with p99 within 1.3x the median (the side-by-side
// figures come from perf/compare.sh). Reported with the network's effective G MAC/s against this
// core's measured FP32 peak (BM_Fp32PeakOneCore).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <numeric>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <vector>
#include <thread>

#include "peak_fma.hpp"
#include "saga/core/allocator.hpp"
#include "saga/core/config.hpp"
#include "saga/model/conv.hpp"
#include "saga/model/inference.hpp"
#include "saga/model/model_file.hpp"
#include "saga/model/networks.hpp"
#include "saga/plan/learned/learned_planner.hpp"
#include "saga/plan/onnx/onnx_planner.hpp"
#include "saga/plan/safety/arrival_planner.hpp"
#include "saga/plan/safety/depth_check.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"

namespace {

using namespace saga;

model::Arch arch_of(int64_t i) {
  return i == 0 ? model::Arch::kSaga : i == 1 ? model::Arch::kSagaNoPpe : model::Arch::kYopo;
}

const world::DepthImage& start_depth() {
  static const world::DepthImage d = [] {
    const world::GeometricWorld w(world::generate_pillars({}, 7));
    Pose p;
    p.position = w.spec().start;
    return world::DepthCamera().render(w, p);
  }();
  return d;
}

// Measured single-core FP32 peak (perf/peak_fma.hpp): arg = lanes, 8 (AVX2) or 16 (AVX-512).
void BM_Fp32PeakOneCore(benchmark::State& state) {
  const int lanes = static_cast<int>(state.range(0));
  if (lanes == 16 && !saga::bench::has_avx512()) {
    state.SkipWithError("this CPU has no AVX-512");
    return;
  }
  const int64_t iters = 1 << 20;
  double sink = 0;
  for (auto _ : state) sink += lanes == 16 ? saga::bench::fma_avx512(iters) : saga::bench::fma_avx2(iters);
  benchmark::DoNotOptimize(sink);
  state.counters["GMACs"] = benchmark::Counter(static_cast<double>(state.iterations()) * iters * (lanes == 16 ? saga::bench::kAvx512Chains : saga::bench::kAvx2Chains) * lanes / 1e9,
                                               benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Fp32PeakOneCore)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

// The planning steps of the benchmark's loop on the pillar map's start frame (goal 30 m ahead,
// 3 m/s), after 20 warm-up steps; sets the label and the median_us, p99_us and mean_us counters
// (the mean holds a guide's search, run every few steps: its amortised cost), map_us and search_us
// (the means of the steps' map and search parts, PlanResult::parts) and returns the median (us).
double time_steps(benchmark::State& state, plan::Planner& planner) {
  plan::PlanRequest r;
  r.depth = &start_depth();
  r.velocity_body = Vec3(3, 0, 0);
  r.goal_body = Vec3(30, 5, 0);
  for (int i = 0; i < 20; ++i) planner.plan(r);
  std::vector<double> us;
  double map_ms = 0.0, search_ms = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const plan::PlanResult result = planner.plan(r);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(result.chosen);
    map_ms += result.parts.map_ms;
    search_ms += result.parts.search_ms;
  }
  const double steps = static_cast<double>(us.size());
  state.counters["mean_us"] = std::accumulate(us.begin(), us.end(), 0.0) / steps;
  state.counters["map_us"] = 1e3 * map_ms / steps;
  state.counters["search_us"] = 1e3 * search_ms / steps;
  std::sort(us.begin(), us.end());
  state.SetLabel(planner.name());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(us.size())))];
  return us[us.size() / 2];
}

// One planning step of a shipped model (models/NAME.pt) at batch 1 on one thread, as saga eval
// builds it (plan::make_flight_planner, configs/default.yaml). range(0): saga, saga-noppe, yopo;
// range(1): 0 = the network alone (normalise, forward, decode, select, 15 quintics), 1 = NAME+check,
// the depth check as saga eval NAME+check flies it, 2 = NAME+guide (the frame fused into the
// local map every step, a route searched every guide.search_every_frames steps: its amortised
// cost), 3 = NAME+guide+check, both fusing the frame before the network plans
// (guide.fuse_beside = false); 4 and 5 the same as flown by default (guide.fuse_beside: the frame
// fused on the guide's thread while the network plans). The
// pillar map's start frame, goal 30 m ahead.
// Counters: the median and p99 of the single steps, and the network's effective G MAC/s.
void BM_PlanningStep(benchmark::State& state) {
  torch::set_num_threads(1);
  const std::string arch = model::to_string(arch_of(state.range(0)));
  static const char* const suffixes[] = {"", "+check", "+guide", "+guide+check", "+guide", "+guide+check"};
  const std::string suffix = suffixes[state.range(1)];
  static const Config config = Config::load(SAGA_BENCH_CONFIG);
  plan::FlightStackConfig fc = plan::read_flight_stack_config(config, SAGA_BENCH_MODELS_DIR);
  fc.guide.fuse_beside = state.range(1) >= 4;
  std::unique_ptr<plan::Planner> planner;
  try {
    planner = plan::make_flight_planner(arch + suffix, fc, 0.0);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const double median = time_steps(state, *planner);
  if (fc.guide.fuse_beside) state.SetLabel(planner->name() + ", fusion beside");
  const double macs = static_cast<double>(model::load_model(std::string(SAGA_BENCH_MODELS_DIR) + "/" + arch + ".pt").net->macs());
  state.counters["GMACs"] = macs / median / 1e3;
}
BENCHMARK(BM_PlanningStep)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2, 3, 4, 5}})
    ->Unit(benchmark::kMicrosecond);

// The same step through an exported network (saga export) run by OpenCV's DNN module, the ONNX
// planner a board without LibTorch flies: $SAGA_BENCH_ONNX_DIR/NAME.onnx (perf/portable.sh
// exports them first; skipped without). range(0) as above.
void BM_OnnxPlanningStep(benchmark::State& state) {
  const char* dir = std::getenv("SAGA_BENCH_ONNX_DIR");
  const std::string arch = model::to_string(arch_of(state.range(0)));
  if (!dir || !*dir) {
    state.SkipWithError("set SAGA_BENCH_ONNX_DIR to a folder of exported NAME.onnx (perf/portable.sh)");
    return;
  }
  std::unique_ptr<plan::OnnxPlanner> planner;
  try {
    planner = plan::OnnxPlanner::from_file(std::string(dir) + "/" + arch + ".onnx");
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  time_steps(state, *planner);
}
BENCHMARK(BM_OnnxPlanningStep)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// The batch-1 question: per-sample forward time at batch 1 and 4 (one thread).
// The arrival check of a frame (saga/plan/safety/arrival_planner.hpp): the stop's duration search and
// the path's clearance in the image. Arg 0: an open field (ground only), where the whole path is
// checked and passes, the worst case; arg 1: the pillar map's start frame, goal 6 m ahead.
void BM_ArrivalCheck(benchmark::State& state) {
  static const world::DepthImage open = [] {
    world::MapSpec m;
    m.bounds = {Vec3(-40, -20, 0), Vec3(40, 20, 6)};
    Pose p;
    p.position = Vec3(0, 0, 1.5);
    return world::DepthCamera().render(world::GeometricWorld(m), p);
  }();
  const world::DepthImage& depth = state.range(0) == 0 ? open : start_depth();
  const plan::ArrivalOptions o;
  State start;
  start.velocity = Vec3(4, 0, 0);
  const Vec3 goal(6, 0.5, 0);
  plan::PathVerdict verdict = plan::PathVerdict::kOutOfView;
  for (auto _ : state) {
    const auto q = plan::arrival_trajectory(start, goal, MotionLimits{4.0, 6.0 * 4.0 * 4.0 / 36.0}, o.search());
    if (q) verdict = plan::check_path_in_depth(*q, depth, world::CameraConfig{}, o.clearance_m, o.blind_radius_m);
    benchmark::DoNotOptimize(verdict);
  }
  state.SetLabel(plan::to_string(verdict));
}
BENCHMARK(BM_ArrivalCheck)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The depth check (saga/plan/safety/depth_check.hpp) of one frame over 15 candidates, without the
// network: 10 m straight candidates at 4 m/s in the lattice's 15 directions, best score straight
// ahead. Arg 0: an open field, the first candidate passes (the common case); arg 1: a wall 2.6 m
// ahead, every candidate and every escape fails and the brake is flown (the worst case).
class LatticeLines final : public plan::Planner {
 public:
  plan::PlanResult plan(const plan::PlanRequest&) override {
    plan::PlanResult res;
    const AnchorLattice lattice;
    for (const Anchor& a : lattice.anchors()) {
      const Vec3 d = a.R_bp * Vec3::UnitX();
      plan::Candidate c;
      c.anchor = a.row * lattice.cols() + a.col;
      c.trajectory = Quintic(State{Vec3::Zero(), 4.0 * Vec3::UnitX(), Vec3::Zero()}, State{10.0 * d, 4.0 * d, Vec3::Zero()}, 2.5);
      c.score = (d - Vec3::UnitX()).norm();
      res.candidates.push_back(c);
    }
    res.chosen = 7;
    return res;
  }
  std::string name() const override { return "lines"; }
};

void BM_DepthCheck(benchmark::State& state) {
  const auto frame = [](bool wall) {
    world::MapSpec m;
    m.bounds = {Vec3(-40, -20, 0), Vec3(40, 20, 6)};
    if (wall)
      for (double y = -8; y <= 8; y += 0.3) m.obstacles.emplace_back(world::Cylinder{Vec3(2.6, y, 0), Vec3(2.6, y, 8), 0.2});
    Pose p;
    p.position = Vec3(0, 0, 1.5);
    return world::DepthCamera().render(world::GeometricWorld(m), p);
  };
  static const world::DepthImage open = frame(false), wall = frame(true);
  // 0: open space, 1: a wall (everything blocked: brake and the look aside), 2: the wall without
  // the look; 3 and 4: open space and the wall without the memory of the last frames (its 30
  // frames are copies of this one here).
  const int arg = static_cast<int>(state.range(0));
  plan::CheckOptions options;
  if (arg == 2) options.look_deg = 0;
  if (arg >= 3) options.memory_frames = 0;
  plan::CheckedPlanner checked(std::make_unique<LatticeLines>(), options, world::CameraConfig{},
                               MotionLimits{4.0, 6.0 * 4.0 * 4.0 / 36.0});
  plan::PlanRequest r;
  r.depth = arg == 0 || arg == 3 ? &open : &wall;
  r.velocity_body = Vec3(4, 0, 0);
  r.goal_body = Vec3(30, 0, 0);
  int anchor = 0;
  for (auto _ : state) {
    const plan::PlanResult res = checked.plan(r);
    anchor = res.best().anchor;
    benchmark::DoNotOptimize(anchor);
  }
  const plan::CheckState chosen = checked.state();
  std::string label = chosen == plan::CheckState::kLattice ? "candidate " + std::to_string(anchor) : to_string(chosen);
  if (chosen == plan::CheckState::kBrake) label = arg == 2 ? "all blocked: brake, no look" : "all blocked: brake and look";
  state.SetLabel(arg >= 3 ? label + ", no memory" : label);
}
BENCHMARK(BM_DepthCheck)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

// Per-sample forward time at batch 1 and 4 (one thread), random weights, each backbone;
// range(2): 0 = the trainable form under NoGradGuard, 1 = the inference form.
void BM_ForwardPerSample(benchmark::State& state) {
  torch::set_num_threads(1);
  torch::NoGradGuard no_grad;
  model::ModelConfig c;
  c.backbone = static_cast<model::BackboneKind>(state.range(1));
  auto net = model::make_network(c);
  net->eval();
  const bool inference = state.range(2) == 1;
  model::InferenceNet fast(*net);
  const int B = static_cast<int>(state.range(0));
  const auto x = torch::rand({B, 1, 96, 160}), o = torch::rand({B, 9});
  const auto once = [&] { return inference ? fast.run(x, o.data_ptr<float>()).score[0] : net->forward(x, o).score[0][0].item<float>(); };
  for (int i = 0; i < 3; ++i) once();
  for (auto _ : state) benchmark::DoNotOptimize(once());
  state.SetLabel(model::to_string(c.backbone) + " batch " + std::to_string(B) + (inference ? " inference" : " trainable"));
  // Rate of (samples / 1e6) inverted: microseconds per sample.
  state.counters["us_per_sample"] = benchmark::Counter(static_cast<double>(state.iterations()) * B / 1e6,
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ForwardPerSample)
    ->ArgsProduct({{1, 4}, {0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

// The cause, layer by layer: LibTorch's native batch-1 path against oneDNN for a late 3x3 layer.
void BM_LateConvBatch1(benchmark::State& state) {
  torch::set_num_threads(1);
  torch::NoGradGuard no_grad;
  model::Conv conv(model::ConvOptions{64, 96, 3, 2, 1, false});
  const auto x = torch::rand({1, 64, 12, 20});
  const bool onednn = state.range(0) == 1;
  for (auto _ : state) {
    if (onednn) {
      benchmark::DoNotOptimize(conv->forward(x).data_ptr());
    } else {
      benchmark::DoNotOptimize(torch::conv2d(x, conv->weight, {}, {2, 2}, {1, 1}).data_ptr());
    }
  }
  state.SetLabel(onednn ? "saga::model::Conv (oneDNN)" : "torch::conv2d (native heuristic)");
}
BENCHMARK(BM_LateConvBatch1)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
