#pragma once
// A map's depth store (depth/map_NNNN.u16, saga/train/dataset.hpp's DepthSource::kStore): every
// sample's depth in millimetres, memory-mapped read-only, its header checked against the sample
// file it was made from. Internal to saga::train.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "saga/train/dataset.hpp"
#include "sample_file.hpp"

namespace saga::train {

// Dataset's store of one map.
class Dataset::Store {
 public:
  // Maps `path` and checks it holds `count` width x height images made from the sample file
  // `sample_file` (of `sample_stamp`; `blob` gives its bytes); throws saga::Error naming what is wrong
  // otherwise. The two checksums (the sample file's and the store's own) are computed once per
  // process for each version of the pair; later opens check the header and sizes only, and do not
  // call `blob`.
  Store(const std::string& path, const std::string& sample_file, const detail::FileStamp& sample_stamp,
        const std::function<const std::string&()>& blob, std::size_t count, int width, int height);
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
