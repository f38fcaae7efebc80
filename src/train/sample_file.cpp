#include "sample_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>

#include "saga/core/error.hpp"
#include "saga/world/image_io.hpp"

namespace saga::train::detail {

std::vector<SampleRecord> read_sample_records(const std::string& blob, const std::string& path, int width, int height,
                                              bool decode, SampleHeader* header_out) {
  SampleHeader h{};
  if (blob.size() < sizeof(h)) throw error("dataset sample file '", path, "' is truncated");
  std::memcpy(&h, blob.data(), sizeof(h));
  if (std::memcmp(h.magic, kSampleMagic, 8) != 0 || h.version != kSampleVersion)
    throw error("'", path, "' is not a saga sample file of version ", kSampleVersion);
  if (static_cast<std::int64_t>(h.width) != width || static_cast<std::int64_t>(h.height) != height)
    throw error("'", path, "' holds ", h.width, "x", h.height, " images, the manifest says ", width, "x", height);
  std::vector<SampleRecord> records;
  size_t pos = sizeof(h);
  for (std::uint32_t s = 0; s < h.count; ++s) {
    if (blob.size() - pos < 52) throw error("dataset sample file '", path, "' is truncated at sample ", s);
    double p6[6];
    std::memcpy(p6, blob.data() + pos, 48);
    std::uint32_t n;
    std::memcpy(&n, blob.data() + pos + 48, 4);
    pos += 52;
    if (blob.size() - pos < n) throw error("dataset sample file '", path, "' is truncated at sample ", s);
    for (double v : p6)
      if (!std::isfinite(v)) throw error("dataset sample file '", path, "': sample ", s, " has a non-finite pose");
    SampleRecord r;
    r.pose.position = Vec3(p6[0], p6[1], p6[2]);
    r.pose.yaw_rad = p6[3];
    r.pose.pitch_rad = p6[4];
    r.pose.roll_rad = p6[5];
    r.offset = pos;
    r.size = n;
    if (decode) {
      const world::DepthImage img =
          world::decode_depth_png_mm(blob.data() + pos, n, "'" + path + "' sample " + std::to_string(s));
      if (img.width != width || img.height != height)
        throw error("dataset sample file '", path, "': sample ", s, " is ", img.width, "x", img.height, ", not ", width,
                    "x", height);
    }
    records.push_back(r);
    pos += n;
  }
  if (pos != blob.size())
    throw error("dataset sample file '", path, "' has ", blob.size() - pos, " bytes after its ", h.count,
                " samples (the header's count is wrong, or the file was appended to)");
  if (header_out) *header_out = h;
  return records;
}

FileStamp file_stamp(const struct stat& st) {
  FileStamp f;
  f.device = static_cast<std::uint64_t>(st.st_dev);
  f.inode = static_cast<std::uint64_t>(st.st_ino);
  f.bytes = static_cast<std::uint64_t>(st.st_size);
  f.mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + static_cast<std::int64_t>(st.st_mtim.tv_nsec);
  f.ctime_ns = static_cast<std::int64_t>(st.st_ctim.tv_sec) * 1000000000 + static_cast<std::int64_t>(st.st_ctim.tv_nsec);
  return f;
}

FileStamp file_stamp(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw error("cannot read '", path, "' (", std::strerror(errno), ")");
  return file_stamp(st);
}

std::shared_ptr<const std::vector<SampleRecord>> sample_records(const std::string& key, const FileStamp& stamp,
                                                                const std::function<std::vector<SampleRecord>()>& parse) {
  struct Entry {
    FileStamp stamp;
    std::shared_ptr<const std::vector<SampleRecord>> records;
  };
  static std::mutex mutex;
  static std::map<std::string, Entry> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end() && it->second.stamp == stamp) return it->second.records;
  }
  auto records = std::make_shared<const std::vector<SampleRecord>>(parse());
  std::lock_guard<std::mutex> lock(mutex);
  cache[key] = {stamp, records};
  return records;
}

}  // namespace saga::train::detail
