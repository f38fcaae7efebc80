#pragma once
// Data-parallel training over processes (saga train --world-size N --rank R --master HOST:PORT,
// or --nproc N on one machine): LibTorch's c10d, the engine of PyTorch's
// DistributedDataParallel, with its Gloo backend for the collectives and its TCP store for the
// rendezvous. Each rank computes the gradient of its share of every global batch; the gradients
// are averaged by all-reduce in buckets launched from the backward pass as each bucket's last
// gradient is made (so the communication overlaps the rest of the backward pass), and the
// batch-norm statistics are taken over all ranks (saga/model/batch_norm.hpp). Every rank then
// takes the same optimiser step, so the weights stay identical on every rank.
#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace saga::train {

struct DistributedConfig {
  int world_size = 1;                 // 1 = one process, no c10d
  int rank = 0;                       // 0 .. world_size - 1; rank 0 writes the run folder
  std::string master = "127.0.0.1:29500";  // HOST:PORT of rank 0's TCP store
  // How long a rank waits for the others, at the rendezvous and at every collective, before the
  // run ends with an error naming what it waited for.
  double timeout_s = 120.0;
  bool enabled() const { return world_size > 1; }
};

// Checks the numbers and the HOST:PORT form; throws saga::Error naming the bad value.
void validate(const DistributedConfig& config);

// Whether this build's LibTorch carries c10d with Gloo (Debian's and PyTorch's do).
bool distributed_available();

// One process's membership of a run: the store, the process group and the collectives the
// trainer needs. Every collective is called by every rank in the same order; each throws
// saga::Error naming the rank, the operation and the timeout when another rank is gone.
class Collective {
 public:
  explicit Collective(const DistributedConfig& config);
  ~Collective();
  Collective(const Collective&) = delete;
  Collective& operator=(const Collective&) = delete;

  int rank() const;
  int world_size() const;
  // Elementwise sum over the ranks, in place (any dtype Gloo sums: float32, float64, int64).
  void all_reduce_sum(torch::Tensor& t);
  // The ranks meet here (a store barrier: it names the ranks that did not arrive).
  void barrier(const std::string& what);
  // Rank 0's `text`, on every rank (through the store).
  std::string broadcast_text(const std::string& what, const std::string& text);
  // Throws on every rank unless every rank passed the same `text` (configuration identity).
  void require_same(const std::string& what, const std::string& text);
  // Every rank says whether its step `what` went well ("" = it did, else its error); throws on
  // every rank, naming the first rank that failed and its error, unless all did.
  void agree(const std::string& what, const std::string& error_here);
  // Rank 0 says `key` is done; the others wait for it up to `timeout_s` (a long job on rank 0,
  // as making the map bank).
  void announce(const std::string& key);
  void await(const std::string& key, double timeout_s);

  // Gradient averaging for `params` (in registration order): registers a hook on each parameter
  // that copies its gradient into its bucket (about `bucket_bytes`, filled in reverse order, as
  // the backward pass makes them) and starts the bucket's all-reduce when the bucket is full.
  void watch_gradients(const std::vector<torch::Tensor>& params, std::int64_t bucket_bytes = 1 << 20);
  // After backward(): waits for every bucket, writes the mean gradient into each parameter's
  // .grad. Returns the seconds spent waiting (communication not hidden by the backward pass).
  double finish_gradients();
  // Figures of the last finish_gradients: bytes all-reduced and the buckets.
  std::int64_t gradient_bytes() const;
  int buckets() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace saga::train
