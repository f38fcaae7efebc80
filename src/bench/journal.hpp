#pragma once
// Private to saga::bench (src/bench/evaluation.cpp).
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "saga/bench/episode_record.hpp"

namespace saga::bench::detail {

// The journal of a resumable evaluation: a header line naming the run, then one record a line.
// Records are round-trip exact (nlohmann-json prints the shortest exact double), so a resumed
// run ends with the same results as an uninterrupted one.
class Journal {
 public:
  // Opens `path` for appending, keeping the records it holds when its header names `identity`
  // (a torn last line is dropped); throws saga::Error for another run's journal.
  Journal(const std::string& path, const std::string& identity);
  ~Journal() {
    if (file_) std::fclose(file_);
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const std::vector<EpisodeRecord>& records() const { return records_; }

  void append(const EpisodeRecord& r);  // one line, flushed; throws saga::Error when it cannot be written


 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
  std::vector<EpisodeRecord> records_;
};

}  // namespace saga::bench::detail
