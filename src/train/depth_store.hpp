#pragma once
// A map's depth store (depth/map_NNNN.u16, saga/train/dataset.hpp's DepthSource::kStore): every
// sample's depth in millimetres, memory-mapped read-only, its header checked against the sample
// file it was made from. Internal to saga::train.
#include <cstddef>
#include <string>
#include <vector>

#include "saga/core/types.hpp"
#include "saga/train/dataset.hpp"

namespace saga::train {

namespace detail {
// One record of a sample file: the pose and where its PNG lies in the file.
struct SampleRecord {
  Pose pose;
  std::size_t offset = 0, size = 0;
};
}  // namespace detail

// Dataset's store of one map.
class Dataset::Store {
 public:
  // Maps `path` and checks it holds `count` width x height images made from the sample file
  // `sample_file` (its bytes `blob`); throws saga::Error naming what is wrong otherwise.
  Store(const std::string& path, const std::string& sample_file, const std::string& blob, std::size_t count, int width,
        int height);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Image k's millimetres (copied out: the mapping's bytes carry no alignment promise).
  void image(std::size_t k, std::vector<float>& depth) const;

  // Writes the store of a sample file (its bytes `blob`, parsed into `records`) at `path`, atomically.
  static void make(const std::string& path, const std::string& sample_file, const std::string& blob,
                   const std::vector<detail::SampleRecord>& records, int width, int height);

 private:
  std::size_t pixels_;
  const unsigned char* data_ = nullptr;
  std::size_t bytes_ = 0;
};

}  // namespace saga::train
