// The classical planners' local map: fusing one 160x96 depth frame into the 0.1 m occupancy grid
// (ray casting with log-odds and the inflation of what changed). Target: one frame
// within 1 ms on one core; and the ESDF of a local region. Run:
//   build/perf/bench_mapping --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Arg: the pixel stride (2 = Ego-planner's skip_pixel and the default; 1 = every pixel).
#include <benchmark/benchmark.h>

#include <cmath>

#include "saga/mapping/local_esdf.hpp"
#include "saga/mapping/occupancy_map.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace {

using namespace saga;

// Frames along the first 8 m of the default map's start-goal line, as a flight sees them.
void BM_FuseDepthFrame(benchmark::State& state) {
  static const world::GeometricWorld w(world::generate_pillars({}, 7));
  const world::CameraConfig camera;
  const Vec3 start = w.spec().start, goal = w.spec().goal;
  const double yaw = std::atan2(goal.y() - start.y(), goal.x() - start.x());
  std::vector<Pose> poses;
  std::vector<world::DepthImage> frames;
  for (int k = 0; k < 30; ++k) {
    Pose p;
    p.position = start + (goal - start).normalized() * (8.0 * k / 30);
    p.yaw_rad = yaw;
    poses.push_back(p);
    frames.push_back(world::DepthCamera(camera).render(w, p));
  }
  mapping::OccupancyConfig config;
  config.pixel_stride = static_cast<int>(state.range(0));
  mapping::OccupancyMap map(config);
  size_t k = 0;
  int rays = 0;
  for (auto _ : state) {
    map.move_to(poses[k].position);
    rays = map.fuse(frames[k], camera, poses[k]);
    k = (k + 1) % frames.size();
  }
  state.SetLabel(std::to_string(rays) + " rays a frame");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_FuseDepthFrame)->Arg(4)->Arg(2)->Arg(1)->Unit(benchmark::kMicrosecond);

// The ESDF of an 8 x 8 x 4 m region around the vehicle (320,000 cells at 0.1 m) after the first
// 30 frames of the flight above; Fast-planner updates its ESDF over such a local range.
void BM_LocalEsdf(benchmark::State& state) {
  static const world::GeometricWorld w(world::generate_pillars({}, 7));
  const world::CameraConfig camera;
  mapping::OccupancyMap map;
  const Vec3 start = w.spec().start, goal = w.spec().goal;
  Pose p;
  p.yaw_rad = std::atan2(goal.y() - start.y(), goal.x() - start.x());
  for (int k = 0; k < 30; ++k) {
    p.position = start + (goal - start).normalized() * (8.0 * k / 30);
    map.move_to(p.position);
    map.fuse(world::DepthCamera(camera).render(w, p), camera, p);
  }
  const world::Aabb region{p.position - Vec3(4, 4, 2), p.position + Vec3(4, 4, 2)};
  mapping::LocalEsdf esdf;
  for (auto _ : state) {
    esdf.compute(map, &region);
    benchmark::DoNotOptimize(esdf.at(map.cell_of(p.position)));
  }
  state.SetLabel(std::to_string(esdf.dims().prod()) + " cells");
}
BENCHMARK(BM_LocalEsdf)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
