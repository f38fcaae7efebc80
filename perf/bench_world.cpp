// World performance: depth rendering, exact distance queries and ESDF construction on the
// default pillar map (docs/benchmark.md's protocol, seed 7). Run:
//   build/perf/bench_world --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Targets: >= 2,000 frames/s at 160x96 on one core; >= 2 M distance queries/s on one
// core; ESDF at 0.1 m in < 5 s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "saga/core/random.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/esdf.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace {

using namespace saga;
using namespace saga::world;

const GeometricWorld& default_world() {
  static const GeometricWorld w(generate_pillars({}, 7));
  return w;
}

Pose start_pose() {
  const auto& s = default_world().spec();
  Pose p;
  p.position = s.start;
  p.yaw_rad = std::atan2(s.goal.y() - s.start.y(), s.goal.x() - s.start.x());
  return p;
}

void BM_RenderDepthFromStart(benchmark::State& state) {
  const DepthCamera camera;
  DepthImage img;
  const Pose pose = start_pose();
  for (auto _ : state) {
    camera.render_into(default_world(), pose, img);
    benchmark::DoNotOptimize(img.depth.data());
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderDepthFromStart)->Unit(benchmark::kMicrosecond);

// Random poses inside the pillar field with full attitude: the typical flight and dataset case.
void BM_RenderDepthRandomPoses(benchmark::State& state) {
  const DepthCamera camera;
  DepthImage img;
  Rng rng(1);
  std::vector<Pose> poses;
  while (poses.size() < 256) {
    Pose p;
    p.position = Vec3(rng.uniform(-38, 38), rng.uniform(-18, 18), rng.uniform(0.5, 4));
    if (default_world().distance(p.position) < 0.5) continue;
    p.yaw_rad = rng.uniform(-kPi, kPi);
    p.pitch_rad = rng.normal(0, deg2rad(10));
    p.roll_rad = rng.normal(0, deg2rad(10));
    poses.push_back(p);
  }
  size_t k = 0;
  for (auto _ : state) {
    camera.render_into(default_world(), poses[k++ % poses.size()], img);
    benchmark::DoNotOptimize(img.depth.data());
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderDepthRandomPoses)->Unit(benchmark::kMicrosecond);

// The poses of a file (SAGA_BENCH_POSES: one "x,y,z,yaw,pitch,roll" line each, metres and
// radians), each rendered once an iteration: the C++ side of perf/python_render.py's comparison.
void BM_RenderDepthPosesFromFile(benchmark::State& state) {
  const char* path = std::getenv("SAGA_BENCH_POSES");
  if (!path || !*path) {
    state.SkipWithError("set SAGA_BENCH_POSES to a file of poses");
    return;
  }
  std::ifstream in(path);
  std::vector<Pose> poses;
  for (std::string line; std::getline(in, line);) {
    Pose p;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &p.position.x(), &p.position.y(), &p.position.z(), &p.yaw_rad,
                    &p.pitch_rad, &p.roll_rad) == 6)
      poses.push_back(p);
  }
  if (poses.empty()) {
    state.SkipWithError("no pose in SAGA_BENCH_POSES");
    return;
  }
  const DepthCamera camera;
  DepthImage img;
  for (auto _ : state) {
    for (const Pose& p : poses) {
      camera.render_into(default_world(), p, img);
      benchmark::DoNotOptimize(img.depth.data());
    }
  }
  state.counters["poses"] = static_cast<double>(poses.size());
}
BENCHMARK(BM_RenderDepthPosesFromFile)->Unit(benchmark::kMillisecond);

// The reference path: one indexed ray per pixel.
void BM_RenderDepthPerRay(benchmark::State& state) {
  const DepthCamera camera;
  std::vector<float> depth;
  const PinholeView view = camera.view(start_pose());
  for (auto _ : state) {
    default_world().render_depth_per_ray(view, depth);
    benchmark::DoNotOptimize(depth.data());
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderDepthPerRay)->Unit(benchmark::kMicrosecond);

void BM_DistanceQueries(benchmark::State& state) {
  Rng rng(2);
  std::vector<Vec3> pts(1 << 16);
  for (auto& p : pts) p = Vec3(rng.uniform(-40, 40), rng.uniform(-20, 20), rng.uniform(0, 6));
  size_t k = 0;
  double sum = 0;
  for (auto _ : state) {
    sum += default_world().distance(pts[k++ & (pts.size() - 1)]);
  }
  benchmark::DoNotOptimize(sum);
  state.counters["queries_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DistanceQueries);

void BM_EsdfBuild(benchmark::State& state) {
  EsdfConfig c;
  c.resolution_m = 0.1;
  c.threads = static_cast<int>(state.range(0));
  size_t nodes = 0;
  for (auto _ : state) {
    const EsdfGrid g = EsdfGrid::build(default_world(), c);
    nodes = g.data().size();
    benchmark::DoNotOptimize(g.data().data());
  }
  state.counters["nodes"] = static_cast<double>(nodes);
}
BENCHMARK(BM_EsdfBuild)->Arg(1)->Arg(0)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
