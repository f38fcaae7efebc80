#include "depth_store.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/world/image_io.hpp"

namespace saga::train {

namespace fs = std::filesystem;
using detail::SampleRecord;

namespace {

// A depth store (depth/NAME.u16): this header, then every sample's millimetres, row-major, in the
// sample file's order.
constexpr char kStoreMagic[8] = {'S', 'A', 'G', 'A', 'D', 'E', 'P', 'T'};
constexpr std::uint32_t kStoreVersion = 1;

struct StoreHeader {
  char magic[8];
  std::uint32_t version, count, width, height;
  std::uint64_t sample_file_bytes;  // the sample file it was made from: its size and CRC-32
  std::uint32_t sample_file_crc;
  std::uint32_t depth_crc;          // CRC-32 of the millimetres after the header
  std::uint32_t reserved[2];        // 0 (no padding anywhere: the bytes are all written)
};
static_assert(sizeof(StoreHeader) == 48, "depth store header layout");

std::uint32_t crc32_of(const void* data, std::size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  for (std::size_t done = 0; done < size;) {  // zlib takes 32-bit lengths
    const uInt n = static_cast<uInt>(std::min<std::size_t>(size - done, 1u << 30));
    crc = crc32(crc, p + done, n);
    done += n;
  }
  return static_cast<std::uint32_t>(crc);
}

// The (store, sample file) versions whose checksums this process has checked.
struct VerifiedPair {
  std::string store;
  detail::FileStamp store_stamp, sample_stamp;
};
std::mutex verified_mutex;
std::vector<VerifiedPair> verified;

bool was_verified(const std::string& store, const detail::FileStamp& a, const detail::FileStamp& b) {
  std::lock_guard<std::mutex> lock(verified_mutex);
  return std::any_of(verified.begin(), verified.end(), [&](const VerifiedPair& v) {
    return v.store == store && v.store_stamp == a && v.sample_stamp == b;
  });
}

}  // namespace


Dataset::Store::Store(const std::string& path, const std::string& sample_file, const detail::FileStamp& sample_stamp,
                      const std::function<const std::string&()>& blob, std::size_t count, int width, int height)
    : pixels_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
  const std::string again = ": delete it and it is made again from '" + sample_file + "'";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw error("cannot open the depth store '", path, "'");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw error("the depth store '", path, "' is not a regular file");
  }
  bytes_ = static_cast<std::size_t>(st.st_size);
  if (bytes_ < sizeof(StoreHeader)) {
    ::close(fd);
    throw error("'", path, "' is not a saga depth store (", bytes_, " bytes, shorter than its header)", again);
  }
  void* p = ::mmap(nullptr, bytes_, PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);  // the mapping keeps the file
  if (p == MAP_FAILED) throw error("cannot map the depth store '", path, "' into memory (", bytes_, " bytes)");
  data_ = static_cast<const unsigned char*>(p);
  try {
    StoreHeader h{};
    std::memcpy(&h, data_, sizeof(h));
    if (std::memcmp(h.magic, kStoreMagic, 8) != 0) throw error("'", path, "' is not a saga depth store", again);
    if (h.version != kStoreVersion)
      throw error("the depth store '", path, "' is of version ", h.version, ", this build reads ", kStoreVersion, again);
    if (h.count != count || static_cast<int>(h.width) != width || static_cast<int>(h.height) != height)
      throw error("the depth store '", path, "' holds ", h.count, " images of ", h.width, "x", h.height, ", its sample file ",
                  count, " of ", width, "x", height, again);
    if (h.sample_file_bytes != sample_stamp.bytes)
      throw error("the depth store '", path, "' was made from another sample file than '", sample_file, "'", again);
    const std::size_t payload = count * pixels_ * 2;
    if (bytes_ != sizeof(StoreHeader) + payload)
      throw error("the depth store '", path, "' has ", bytes_, " bytes, its header says ", sizeof(StoreHeader) + payload,
                  " (truncated or appended to)", again);
    const detail::FileStamp store_stamp = detail::file_stamp(st);  // of the file mapped
    if (!was_verified(path, store_stamp, sample_stamp)) {
      const std::string& bytes = blob();
      if (h.sample_file_bytes != bytes.size() || h.sample_file_crc != crc32_of(bytes.data(), bytes.size()))
        throw error("the depth store '", path, "' was made from another sample file than '", sample_file, "'", again);
      if (h.depth_crc != crc32_of(data_ + sizeof(StoreHeader), payload))
        throw error("the depth store '", path, "' is damaged (its checksum does not match its contents)", again);
      std::lock_guard<std::mutex> lock(verified_mutex);
      verified.push_back({path, store_stamp, sample_stamp});
    }
  } catch (...) {
    ::munmap(const_cast<unsigned char*>(data_), bytes_);
    throw;
  }
}

Dataset::Store::~Store() { ::munmap(const_cast<unsigned char*>(data_), bytes_); }

void Dataset::Store::image(std::size_t k, std::vector<float>& depth) const {
  depth.resize(pixels_);
  const unsigned char* src = data_ + sizeof(StoreHeader) + k * pixels_ * 2;
  for (std::size_t i = 0; i < pixels_; ++i) {
    std::uint16_t mm;
    std::memcpy(&mm, src + 2 * i, 2);
    depth[i] = world::depth_from_millimetres(mm);
  }
}

void Dataset::Store::make(const std::string& path, const std::string& sample_file, const std::string& blob,
                 const std::vector<SampleRecord>& records, int width, int height) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::string out(sizeof(StoreHeader) + records.size() * pixels * 2, '\0');
  char* mm = out.data() + sizeof(StoreHeader);
  for (std::size_t k = 0; k < records.size(); ++k) {
    const world::DepthImage img = world::decode_depth_png_mm(blob.data() + records[k].offset, records[k].size,
                                                             "'" + sample_file + "' sample " + std::to_string(k));
    if (img.width != width || img.height != height)
      throw error("dataset sample file '", sample_file, "': sample ", k, " is ", img.width, "x", img.height, ", not ",
                  width, "x", height);
    for (std::size_t i = 0; i < pixels; ++i) {
      const std::uint16_t v = world::depth_to_millimetres(img.depth[i]);
      std::memcpy(mm + 2 * (k * pixels + i), &v, 2);
    }
  }
  StoreHeader h{};
  std::memcpy(h.magic, kStoreMagic, 8);
  h.version = kStoreVersion;
  h.count = static_cast<std::uint32_t>(records.size());
  h.width = static_cast<std::uint32_t>(width);
  h.height = static_cast<std::uint32_t>(height);
  h.sample_file_crc = crc32_of(blob.data(), blob.size());
  h.sample_file_bytes = blob.size();
  h.depth_crc = crc32_of(mm, records.size() * pixels * 2);
  std::memcpy(out.data(), &h, sizeof(h));
  fs::create_directories(fs::path(path).parent_path());
  write_file_atomically(path, out);
}

}  // namespace saga::train
