#include "saga/plan/onnx/onnx_file.hpp"

#include <cstdint>

#include "saga/core/error.hpp"

namespace saga::plan {

namespace {

// A protobuf message's bytes, read field by field (the wire format: a varint key = field << 3 |
// wire type, then a varint, a fixed 64 or 32 bits, or a varint length and that many bytes).
class Wire {
 public:
  Wire(const std::string& bytes, std::size_t begin, std::size_t end, const std::string& source)
      : b_(bytes), at_(begin), end_(end), source_(source) {}
  bool done() const { return at_ >= end_; }

  std::uint64_t varint() {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (at_ >= end_) fail("a varint runs past the end");
      const auto byte = static_cast<unsigned char>(b_[at_++]);
      v |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      if (!(byte & 0x80)) return v;
    }
    fail("a varint is longer than 10 bytes");
  }

  // The next field: its number and wire type; for wire type 2 (bytes) `begin`/`end` bound them.
  void field(std::uint64_t& number, int& type, std::size_t& begin, std::size_t& end) {
    const std::uint64_t key = varint();
    number = key >> 3;
    type = static_cast<int>(key & 7);
    if (number == 0) fail("a field numbered 0");
    switch (type) {
      case 0: varint(); break;
      case 1: skip(8); break;
      case 5: skip(4); break;
      case 2: {
        const std::uint64_t n = varint();
        if (n > end_ - at_) fail("a length of " + std::to_string(n) + " bytes runs past the end");
        begin = at_;
        end = at_ + static_cast<std::size_t>(n);
        at_ = end;
        break;
      }
      default: fail("wire type " + std::to_string(type) + " (groups or no type at all)");
    }
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw error("'", source_, "' is not an ONNX model (", what, " at byte ", at_, ")");
  }

 private:
  void skip(std::size_t n) {
    if (n > end_ - at_) fail("a fixed-size field runs past the end");
    at_ += n;
  }
  const std::string& b_;
  std::size_t at_, end_;
  const std::string& source_;
};

}  // namespace

std::map<std::string, std::string> onnx_metadata(const std::string& bytes, const std::string& source) {
  constexpr std::uint64_t kMetadataProps = 14, kKey = 1, kValue = 2;
  std::map<std::string, std::string> out;
  Wire model(bytes, 0, bytes.size(), source);
  if (model.done()) model.fail("an empty file");
  bool graph = false;
  while (!model.done()) {
    std::uint64_t number = 0;
    int type = 0;
    std::size_t begin = 0, end = 0;
    model.field(number, type, begin, end);
    if (number == 7 && type == 2) graph = true;  // ModelProto.graph
    if (number != kMetadataProps) continue;
    if (type != 2) model.fail("metadata_props of wire type " + std::to_string(type));
    Wire entry(bytes, begin, end, source);
    std::string key, value;
    while (!entry.done()) {
      std::uint64_t n = 0;
      int t = 0;
      std::size_t b = 0, e = 0;
      entry.field(n, t, b, e);
      if ((n == kKey || n == kValue) && t == 2) (n == kKey ? key : value) = bytes.substr(b, e - b);
    }
    if (!out.emplace(key, value).second) throw error("'", source, "': the ONNX metadata key '", key, "' appears twice");
  }
  if (!graph) model.fail("no graph");
  return out;
}

}  // namespace saga::plan
