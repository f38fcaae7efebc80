#include "batch.hpp"

#include <ctime>

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include <algorithm>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/parallel.hpp"
#include "saga/model/convert.hpp"

namespace saga::train::detail {

Batch allocate_batch(int count, int height, int width) {
  Batch b;
  b.depth = torch::empty({count, 1, height, width}, torch::kFloat32);
  b.obs = torch::empty({count, 9}, torch::kFloat32);
  b.in.velocity = torch::empty({count, 3}, torch::kFloat32);
  b.in.acceleration = torch::empty({count, 3}, torch::kFloat32);
  b.in.goal = torch::empty({count, 3}, torch::kFloat32);
  b.in.R_wb = torch::empty({count, 3, 3}, torch::kFloat32);
  b.in.position = torch::empty({count, 3}, torch::kFloat32);
  b.in.map_index = torch::empty({count}, torch::kInt64);
  return b;
}

void fill_slot(Batch& b, int k, const float* depth_m, const Pose& pose, const MotionSample& m, std::int64_t map_index,
               const model::ModelConfig& mc) {
  const int H = static_cast<int>(b.depth.size(2)), W = static_cast<int>(b.depth.size(3));
  model::depth_into_tensor(depth_m, W, H, mc.max_depth_m, b.depth.data_ptr<float>() + static_cast<size_t>(k) * H * W);
  const Observation o = normalize_observation(m.velocity_body, m.accel_body, m.goal_body, mc.limits, mc.goal_scale_m);
  const Mat3 R = world_from_body(pose);
  float* v = b.in.velocity.data_ptr<float>() + 3 * k;
  float* a = b.in.acceleration.data_ptr<float>() + 3 * k;
  float* g = b.in.goal.data_ptr<float>() + 3 * k;
  float* p = b.in.position.data_ptr<float>() + 3 * k;
  float* r = b.in.R_wb.data_ptr<float>() + 9 * k;
  for (int j = 0; j < 3; ++j) {
    v[j] = static_cast<float>(m.velocity_body(j));
    a[j] = static_cast<float>(m.accel_body(j));
    g[j] = static_cast<float>(m.goal_body(j));
    p[j] = static_cast<float>(pose.position(j));
    for (int i = 0; i < 3; ++i) r[3 * j + i] = static_cast<float>(R(j, i));
  }
  float* ob = b.obs.data_ptr<float>() + 9 * k;
  for (int j = 0; j < 9; ++j) ob[j] = static_cast<float>(o(j));
  b.in.map_index.data_ptr<std::int64_t>()[k] = map_index;
}

Batch make_batch(const Dataset& ds, const std::vector<std::int64_t>& order, std::int64_t first, int count,
                 std::uint64_t aug_seed, const model::ModelConfig& mc, const AugmentConfig& aug, bool sensed_depth) {
  Batch b = allocate_batch(count, ds.height(), ds.width());
  for (int k = 0; k < count; ++k) {
    const std::int64_t idx = order[static_cast<size_t>(first + k)];
    Sample s = ds.sample(idx);
    const std::uint64_t seed = derive_seed(aug_seed, static_cast<std::uint64_t>(idx));
    Rng rng(seed);
    const MotionSample m = draw_motion(rng, s.pose, mc.limits, aug);
    if (sensed_depth) sense_depth(s.depth, ds.width(), ds.height(), aug, seed);
    fill_slot(b, k, s.depth.data(), s.pose, m, s.map, mc);
  }
  return b;
}

namespace {
// The loader shares the cores with the step's LibTorch threads, which wait for one another at
// every parallel region: where the loader takes a core from one of them, all of them wait. At a
// lower priority it runs in the gaps instead (docs/performance.md).
void lower_thread_priority() {
#if defined(__linux__)
  ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);  // failure is harmless
#endif
}
}  // namespace

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

Loader::Loader(std::function<Batch(std::int64_t)> make, std::int64_t first, std::int64_t last)
    : make_(std::move(make)), thread_([this, first, last] { run(first, last); }) {}

Loader::~Loader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

Batch Loader::next() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return !queue_.empty() || !error_.empty(); });
  if (!error_.empty()) throw Error(error_);
  Batch b = std::move(queue_.front());
  queue_.pop_front();
  cv_.notify_all();
  return b;
}

void Loader::run(std::int64_t first, std::int64_t last) {
  lower_thread_priority();
  for (std::int64_t s = first; s < last; ++s) {
    Batch b;
    try {
      const double cpu0 = thread_cpu_seconds();
      b = make_(s);
      cpu_s_.store(cpu_s_.load() + thread_cpu_seconds() - cpu0);  // one writer: this thread
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
      cv_.notify_all();
      return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return queue_.size() < 4 || stop_; });
    if (stop_) return;
    queue_.push_back(std::move(b));
    cv_.notify_all();
  }
}

int use_threads(const TrainConfig& tc) {
  // 0: every core. The loader (about 1 ms of CPU a batch from a depth store) and the next group's
  // read run beside LibTorch's threads at a lower priority; on 2 cores two threads train 1.16x
  // faster than one beside them (docs/performance.md).
  const int threads = resolve_threads(tc.threads);
  torch::set_num_threads(threads);
  return threads;
}

}  // namespace saga::train::detail
