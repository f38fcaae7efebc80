// PCD (ascii, binary, binary_compressed) reading and writing: the header, the byte layout of a
// point it gives, and one decoder per encoding.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>

#include "point_cloud_parts.hpp"
#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/world/point_cloud_io.hpp"

namespace saga::world {

using detail::append_float;
using detail::host_is_little_endian;
using detail::next_line;
using detail::read_scalar;
using detail::split;

namespace {

// No cloud is larger: 2^31 points, and at most 1024 bytes a point.
constexpr long long kMaxPoints = 1LL << 31;
constexpr long long kMaxPointBytes = 1024;

// LZF decompression (the codec of PCD's binary_compressed).
std::string lzf_decompress(const unsigned char* in, size_t in_len, size_t out_len, const std::string& path) {
  std::string out(out_len, '\0');
  size_t ip = 0, op = 0;
  auto corrupt = [&]() { return error("PCD file '", path, "': corrupt binary_compressed data"); };
  while (ip < in_len) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1;
      if (ip + len > in_len || op + len > out_len) throw corrupt();
      std::memcpy(&out[op], in + ip, len);
      ip += len;
      op += len;
    } else {
      size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_len) throw corrupt();
        len += in[ip++];
      }
      if (ip >= in_len) throw corrupt();
      const size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      len += 2;
      if (back > op || op + len > out_len) throw corrupt();
      for (size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
    }
  }
  if (op != out_len) throw corrupt();
  return out;
}

// What a PCD header says.
struct PcdHeader {
  std::vector<std::string> fields, types;
  std::vector<int> sizes, counts;
  long long width = -1, height = 1, points = -1;
  std::string encoding;  // ascii, binary or binary_compressed
  size_t data_begin = 0;  // the first byte after the DATA line
};

// Where x, y and z are in one point's bytes (binary) or values (ascii).
struct PcdLayout {
  long long stride = 0;      // bytes a point
  long long columns = 0;     // values a point
  int xyz_column[3] = {-1, -1, -1};
  long long xyz_offset[3] = {0, 0, 0};
  int xyz_size[3] = {4, 4, 4};
  std::vector<long long> field_offset;  // bytes before each field in a point
};

int parse_int(const std::string& t, long long lo, long long hi, const std::string& what, const std::string& path) {
  char* end = nullptr;
  const long long v = std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || *end != '\0' || v < lo || v > hi)
    throw error("PCD file '", path, "': ", what, " '", t, "' is not an integer in [", lo, ", ", hi, "]");
  return static_cast<int>(v);
}

long long parse_count(const std::string& t, const std::string& what, const std::string& path) {
  char* end = nullptr;
  const long long v = std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || *end != '\0' || v < 0 || v > kMaxPoints)
    throw error("PCD file '", path, "': ", what, " '", t, "' is not a count in [0, ", kMaxPoints, "]");
  return v;
}

PcdHeader read_pcd_header(const std::string& data, const std::string& path) {
  PcdHeader h;
  std::string line;
  size_t pos = 0;
  while (h.encoding.empty()) {
    if (!next_line(data, pos, line)) throw error("PCD file '", path, "': header ends before a DATA line");
    const auto tok = split(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string& key = tok[0];
    const std::vector<std::string> rest(tok.begin() + 1, tok.end());
    if (key != "VERSION" && key != "VIEWPOINT" && key != "FIELDS" && key != "TYPE" && key != "SIZE" && key != "COUNT" &&
        rest.size() != 1)
      throw error("PCD file '", path, "': malformed header line '", line, "'");
    if (key == "FIELDS") h.fields = rest;
    else if (key == "SIZE") for (auto& t : rest) h.sizes.push_back(parse_int(t, 1, 8, "SIZE", path));
    else if (key == "TYPE") h.types = rest;
    else if (key == "COUNT") for (auto& t : rest) h.counts.push_back(parse_int(t, 1, kMaxPointBytes, "COUNT", path));
    else if (key == "WIDTH") h.width = parse_count(rest[0], "WIDTH", path);
    else if (key == "HEIGHT") h.height = parse_count(rest[0], "HEIGHT", path);
    else if (key == "POINTS") h.points = parse_count(rest[0], "POINTS", path);
    else if (key == "DATA") h.encoding = rest[0];
    else if (key != "VERSION" && key != "VIEWPOINT")
      throw error("PCD file '", path, "': unknown header line '", line, "'");
  }
  h.data_begin = pos;
  if (h.counts.empty()) h.counts.assign(h.fields.size(), 1);
  if (h.fields.empty() || h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size() ||
      h.counts.size() != h.fields.size())
    throw error("PCD file '", path, "': FIELDS, SIZE, TYPE and COUNT must list the same number of entries");
  if (h.width >= 0 && h.width * h.height > kMaxPoints)
    throw error("PCD file '", path, "': WIDTH x HEIGHT ", h.width, " x ", h.height, " exceeds ", kMaxPoints, " points");
  if (h.points < 0) h.points = h.width < 0 ? 0 : h.width * h.height;
  if (h.width >= 0 && h.width * h.height != h.points)
    throw error("PCD file '", path, "': POINTS ", h.points, " does not match WIDTH x HEIGHT ", h.width, " x ", h.height);
  return h;
}

PcdLayout pcd_layout(const PcdHeader& h, const std::string& path) {
  PcdLayout l;
  for (size_t f = 0; f < h.fields.size(); ++f) {
    const std::string& type = h.types[f];
    const int size = h.sizes[f];
    const bool valid = (type == "F" && (size == 4 || size == 8)) ||
                       ((type == "I" || type == "U") && (size == 1 || size == 2 || size == 4 || size == 8));
    if (!valid)
      throw error("PCD file '", path, "': field '", h.fields[f], "' has TYPE ", type, " and SIZE ", size,
                  " (expected F of 4 or 8 bytes, or I or U of 1, 2, 4 or 8)");
    l.field_offset.push_back(l.stride);
    for (int k = 0; k < 3; ++k)
      if (h.fields[f] == std::string(1, "xyz"[k])) {
        if (type != "F") throw error("PCD file '", path, "': field ", h.fields[f], " must have TYPE F");
        l.xyz_column[k] = static_cast<int>(l.columns);
        l.xyz_offset[k] = l.stride;
        l.xyz_size[k] = size;
      }
    l.stride += static_cast<long long>(size) * h.counts[f];
    l.columns += h.counts[f];
    if (l.stride > kMaxPointBytes)
      throw error("PCD file '", path, "': a point takes more than ", kMaxPointBytes, " bytes");
  }
  for (int k = 0; k < 3; ++k)
    if (l.xyz_column[k] < 0)
      throw error("PCD file '", path, "': no field '", "xyz"[k], "' (FIELDS lists ", h.fields.size(), " fields)");
  return l;
}

// Appends a point with finite coordinates (others are dropped: no return).
void push_finite(PointCloud& cloud, const double (&v)[3]) {
  if (std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))
    cloud.emplace_back(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
}

void decode_ascii(const std::string& data, const PcdHeader& h, const PcdLayout& l, const std::string& path,
                  PointCloud& cloud) {
  size_t pos = h.data_begin;
  std::string line;
  for (long long i = 0; i < h.points; ++i) {
    if (!next_line(data, pos, line))
      throw error("PCD file '", path, "': truncated, ", i, " of ", h.points, " points present");
    const auto tok = split(line);
    if (static_cast<long long>(tok.size()) != l.columns)
      throw error("PCD file '", path, "': point ", i, " has ", tok.size(), " values, expected ", l.columns);
    double v[3];
    for (int k = 0; k < 3; ++k) {
      const std::string& t = tok[static_cast<size_t>(l.xyz_column[k])];
      char* end = nullptr;
      v[k] = std::strtod(t.c_str(), &end);
      if (end == t.c_str()) throw error("PCD file '", path, "': point ", i, ": '", t, "' is not a number");
    }
    push_finite(cloud, v);
  }
  for (; next_line(data, pos, line);)
    if (!split(line).empty())
      throw error("PCD file '", path, "': more data than its ", h.points, " points (POINTS too low?)");
}

void decode_binary(const std::string& data, const PcdHeader& h, const PcdLayout& l, const std::string& path,
                   PointCloud& cloud) {
  const size_t need = static_cast<size_t>(h.points) * static_cast<size_t>(l.stride);
  const size_t have = data.size() - h.data_begin;
  if (have < need) throw error("PCD file '", path, "': truncated, ", have, " bytes of binary data, expected ", need);
  if (have > need)
    throw error("PCD file '", path, "': ", have, " bytes of binary data, more than its ", h.points, " points of ",
                l.stride, " bytes (POINTS or SIZE wrong?)");
  const auto* base = reinterpret_cast<const unsigned char*>(data.data() + h.data_begin);
  const bool swap = !host_is_little_endian();
  for (long long i = 0; i < h.points; ++i) {
    const unsigned char* p = base + static_cast<size_t>(i) * static_cast<size_t>(l.stride);
    double v[3];
    for (int k = 0; k < 3; ++k) v[k] = read_scalar(p + l.xyz_offset[k], 'F', l.xyz_size[k], swap);
    push_finite(cloud, v);
  }
}

// Column-major: each field's values for all points, one field after another.
void decode_compressed(const std::string& data, const PcdHeader& h, const PcdLayout& l, const std::string& path,
                       PointCloud& cloud) {
  const size_t pos = h.data_begin;
  if (data.size() - pos < 8) throw error("PCD file '", path, "': truncated before the compressed sizes");
  std::uint32_t csize, usize;
  std::memcpy(&csize, data.data() + pos, 4);
  std::memcpy(&usize, data.data() + pos + 4, 4);
  if (data.size() - pos - 8 < csize) throw error("PCD file '", path, "': truncated, compressed data needs ", csize, " bytes");
  if (static_cast<long long>(usize) != h.points * l.stride)
    throw error("PCD file '", path, "': uncompressed size ", usize, " does not match ", h.points, " points of ",
                l.stride, " bytes");
  const std::string raw = lzf_decompress(reinterpret_cast<const unsigned char*>(data.data() + pos + 8), csize, usize, path);
  const auto* base = reinterpret_cast<const unsigned char*>(raw.data());
  const bool swap = !host_is_little_endian();
  for (long long i = 0; i < h.points; ++i) {
    double v[3];
    for (int k = 0; k < 3; ++k) {
      const size_t off = static_cast<size_t>(l.xyz_offset[k] * h.points + i * l.xyz_size[k]);
      v[k] = read_scalar(base + off, 'F', l.xyz_size[k], swap);
    }
    push_finite(cloud, v);
  }
}

}  // namespace

PointCloud read_pcd(const std::string& path) {
  const std::string data = read_file(path, "PCD file");
  const PcdHeader h = read_pcd_header(data, path);
  const PcdLayout l = pcd_layout(h, path);
  PointCloud cloud;
  if (h.encoding == "ascii") {
    decode_ascii(data, h, l, path, cloud);
  } else if (h.encoding == "binary") {
    decode_binary(data, h, l, path, cloud);
  } else if (h.encoding == "binary_compressed") {
    decode_compressed(data, h, l, path, cloud);
  } else {
    throw error("PCD file '", path, "': DATA '", h.encoding, "' (expected ascii, binary or binary_compressed)");
  }
  if (cloud.empty()) throw error("PCD file '", path, "' holds no finite points");
  return cloud;
}

void write_pcd(const PointCloud& cloud, const std::string& path, PcdEncoding encoding) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
    << "COUNT 1 1 1\nWIDTH " << cloud.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << cloud.size()
    << "\nDATA " << (encoding == PcdEncoding::kAscii ? "ascii" : "binary") << "\n";
  std::string s = h.str();
  if (encoding == PcdEncoding::kAscii) {
    std::ostringstream body;
    body.precision(9);
    for (const auto& p : cloud) body << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    s += body.str();
  } else {
    const bool swap = !host_is_little_endian();
    for (const auto& p : cloud)
      for (int k = 0; k < 3; ++k) append_float(s, p(k), swap);
  }
  write_file_atomically(path, s);
}

}  // namespace saga::world
