// The C++ side of perf/compare.sh: times one form of a model file's network and prints one line
// in the format of perf/pytorch/time_twin.py.
//
//   bench_forward --model models/saga.pt --mode forward --batch 1 --iters 300
//
// Modes:
//   step       LearnedPlanner::plan, batch 1: normalise, forward, decode, select, 15 quintics
//   forward    the inference form (saga/model/inference.hpp) alone
//   trainable  the trainable PlannerNet under NoGradGuard (the form planning used before)
//   peak       this core's measured FP32 FMA peak (perf/peak_fma.hpp); no model needed
// Also prints the minor page faults per call over the timed calls (after the warm-up).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "peak_fma.hpp"
#include "saga/core/allocator.hpp"
#include "saga/core/error.hpp"
#include "saga/model/inference.hpp"
#include "saga/model/model_file.hpp"
#include "saga/plan/learned/learned_planner.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace {

using namespace saga;

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "bench_forward: %s\nusage: bench_forward --model FILE --mode step|forward|trainable|peak [--batch N] "
               "[--threads N] [--iters N]\n",
               why.c_str());
  std::exit(2);
}

int positive(const char* flag, const char* value) {
  char* end = nullptr;
  const long v = std::strtol(value, &end, 10);
  if (*end != '\0' || v < 1 || v > 100000) usage(std::string(flag) + " must be an integer in [1, 100000], got '" + value + "'");
  return static_cast<int>(v);
}

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

template <class F>
void time_calls(const std::string& mode, const std::string& arch, long long macs, int batch, int threads, int iters,
                F&& call) {
  for (int i = 0; i < 20; ++i) call();
  std::vector<double> us;
  us.reserve(static_cast<size_t>(iters));
  const long faults0 = minor_faults();
  for (int i = 0; i < iters; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    call();
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  const double faults = static_cast<double>(minor_faults() - faults0) / iters;
  std::sort(us.begin(), us.end());
  const double med = us[us.size() / 2];
  const double p99 = us[std::min(us.size() - 1, static_cast<size_t>(0.99 * static_cast<double>(us.size())))];
  std::printf("mode=cpp-%s arch=%s batch=%d threads=%d iters=%d median_us=%.1f p99_us=%.1f per_sample_us=%.1f "
              "faults_per_call=%.2f macs=%lld\n",
              mode.c_str(), arch.c_str(), batch, threads, iters, med, p99, med / batch, faults, macs);
}

}  // namespace

int main(int argc, char** argv) {
  std::string model, mode;
  int batch = 1, threads = 1, iters = 300;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage("option " + a + " needs a value");
    const char* v = argv[++i];
    if (a == "--model") model = v;
    else if (a == "--mode") mode = v;
    else if (a == "--batch") batch = positive("--batch", v);
    else if (a == "--threads") threads = positive("--threads", v);
    else if (a == "--iters") iters = positive("--iters", v);
    else usage("unknown option " + a);
  }
  if (mode == "peak") {
    const bool wide = saga::bench::has_avx512();
    std::printf("mode=cpp-peak lanes=%d peak_gmacs=%.1f\n", wide ? 16 : 8, saga::bench::peak_gmacs(wide ? 16 : 8));
    return 0;
  }
  if (model.empty()) usage("--model is required");
  if (mode != "step" && mode != "forward" && mode != "trainable") usage("--mode must be step, forward, trainable or peak");
  if (mode == "step" && batch != 1) usage("--mode step plans one frame: --batch must be 1");
  keep_freed_memory();  // as the saga program does (saga/core/allocator.hpp)
  torch::set_num_threads(threads);
  try {
    model::LoadedModel loaded = model::load_model(model);
    loaded.net->eval();
    const model::ModelConfig mc = loaded.net->config();
    const std::string arch = model::to_string(mc.arch);
    const long long macs = loaded.net->macs();
    torch::manual_seed(1);
    const auto depth = torch::rand({batch, 1, mc.input_height, mc.input_width});
    const auto obs = torch::rand({batch, 9}) * 2 - 1;
    if (mode == "trainable") {
      time_calls(mode, arch, macs, batch, threads, iters, [&] {
        torch::NoGradGuard no_grad;
        return loaded.net->forward(depth, obs);
      });
    } else if (mode == "forward") {
      model::InferenceNet fast(*loaded.net);
      std::fprintf(stderr, "bench_forward: %s\n", fast.describe().c_str());
      time_calls(mode, arch, macs, batch, threads, iters, [&] { return fast.run(depth, obs.data_ptr<float>()).u[0]; });
    } else {
      plan::LearnedPlannerOptions o;
      o.threads = threads;
      plan::LearnedPlanner planner(loaded.net, o);
      const world::GeometricWorld w(world::generate_pillars({}, 7));
      Pose p;
      p.position = w.spec().start;
      const world::DepthImage d = world::DepthCamera().render(w, p);
      plan::PlanRequest r;
      r.depth = &d;
      r.velocity_body = Vec3(3, 0, 0);
      r.goal_body = Vec3(30, 5, 0);
      time_calls(mode, arch, macs, batch, threads, iters, [&] { return planner.plan(r).chosen; });
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_forward: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
