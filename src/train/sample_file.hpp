#pragma once
// A map's sample file (samples/map_NNNN.bin of a saga dataset folder, saga/train/dataset.hpp): a
// 32-byte header, then for every sample its pose (six doubles) and its depth as a 16-bit PNG.
// Its header, its parser, and the records parsed once per process. Internal to saga::train.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "saga/core/types.hpp"

namespace saga::train::detail {

constexpr char kSampleMagic[8] = {'S', 'A', 'G', 'A', 'S', 'M', 'P', 'L'};
constexpr std::uint32_t kSampleVersion = 1;

struct SampleHeader {
  char magic[8];
  std::uint32_t version, count, width, height;
  std::uint64_t map_seed;
};
static_assert(sizeof(SampleHeader) == 32, "sample header layout");
// One record of a sample file: the pose and where its PNG lies in the file.
struct SampleRecord {
  Pose pose;
  std::size_t offset = 0, size = 0;
};

// What tells one version of a file from another without reading it: its device, inode, size and
// modification time (an atomic rewrite gives a new inode, an edit a new time).
struct FileStamp {
  std::uint64_t device = 0, inode = 0, bytes = 0;
  std::int64_t mtime_ns = 0, ctime_ns = 0;  // ctime: changed by every write, and no one can set it
  bool operator==(const FileStamp& o) const {
    return device == o.device && inode == o.inode && bytes == o.bytes && mtime_ns == o.mtime_ns &&
           ctime_ns == o.ctime_ns;
  }
};
FileStamp file_stamp(const std::string& path);  // throws saga::Error naming the path if it cannot be read
FileStamp file_stamp(const struct stat& st);    // of a file already open (fstat)

// A sample file's records (its poses and PNG offsets), parsed once per process for each version of
// the file (`key`: its path and the image size it was parsed for): a run visits each bank map
// about ten times. Safe from several threads.
std::shared_ptr<const std::vector<SampleRecord>> sample_records(const std::string& key, const FileStamp& stamp,
                                                                const std::function<std::vector<SampleRecord>()>& parse);

// Parses and checks a whole sample file: the header (magic, version, image size), every
// record's pose (finite) and PNG extent, nothing after the last record; with `decode`, every
// PNG is decoded and checked for its size as well. Throws saga::Error naming the file and sample.
std::vector<SampleRecord> read_sample_records(const std::string& blob, const std::string& path, int width, int height,
                                              bool decode, SampleHeader* header_out = nullptr);

}  // namespace saga::train::detail
