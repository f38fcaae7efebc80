#pragma once
// A training batch (the network's inputs, the cost's and the ESDFs its map indices refer to), how
// one is filled from samples, and the loader that makes an epoch's batches on a thread of its own
// while the network trains on the previous ones. Internal to saga::train.
#include <torch/torch.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "saga/model/networks.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/trainer.hpp"

namespace saga::train::detail {

// One batch: the network's inputs and the cost's, and the ESDFs its map indices refer to.
struct Batch {
  torch::Tensor depth, obs;
  CostInputs in;
  std::shared_ptr<const EsdfBank> esdf;
  std::shared_ptr<const void> keep;  // what else the batch's maps need alive
};

// An empty batch of `count` samples of H x W depth.
Batch allocate_batch(int count, int height, int width);
// Slot k of `b`: the depth (metres) as the network sees it, the observation and the cost's inputs.
void fill_slot(Batch& b, int k, const float* depth_m, const Pose& pose, const MotionSample& m, std::int64_t map_index,
               const model::ModelConfig& mc);

// Samples order[first, first + count) with their motion states drawn from `aug_seed`;
// `sensed_depth` (training batches): their depth through the stereo model at aug.stereo_share.
Batch make_batch(const Dataset& ds, const std::vector<std::int64_t>& order, std::int64_t first, int count,
                 std::uint64_t aug_seed, const model::ModelConfig& mc, const AugmentConfig& aug,
                 bool sensed_depth = false);

// Background producer of the batches of one epoch, so that decoding overlaps the network.
class Loader {
 public:
  Loader(std::function<Batch(std::int64_t)> make, std::int64_t first, std::int64_t last);
  ~Loader();
  Batch next();  // the next batch in order; rethrows the producer's error as saga::Error
  double cpu_seconds() const { return cpu_s_.load(); }  // the producer's CPU time so far, making batches

 private:
  void run(std::int64_t first, std::int64_t last);

  std::function<Batch(std::int64_t)> make_;  // batch of a step
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Batch> queue_;  // made, not yet taken (at most 4)
  std::string error_;        // the producer's error, if any
  bool stop_ = false;        // the consumer is gone
  std::atomic<double> cpu_s_{0.0};
  std::thread thread_;
};

// The calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID), seconds.
double thread_cpu_seconds();

// LibTorch's intra-op threads for train.threads (0 = every core); returns the count.
int use_threads(const TrainConfig& tc);

}  // namespace saga::train::detail
