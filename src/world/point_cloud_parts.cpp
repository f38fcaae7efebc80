#include "point_cloud_parts.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <sstream>

namespace saga::world::detail {

bool next_line(const std::string& data, size_t& pos, std::string& line) {
  if (pos >= data.size()) return false;
  const size_t end = data.find('\n', pos);
  line = data.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  pos = end == std::string::npos ? data.size() : end + 1;
  return true;
}

std::vector<std::string> split(const std::string& line) {
  std::istringstream ss(line);
  std::vector<std::string> out;
  for (std::string t; ss >> t;) out.push_back(t);
  return out;
}

bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

double read_scalar(const unsigned char* p, char type, int size, bool swap) {
  unsigned char buf[8];
  std::memcpy(buf, p, static_cast<size_t>(size));
  if (swap) std::reverse(buf, buf + size);
  if (type == 'F') {
    if (size == 4) {
      float f;
      std::memcpy(&f, buf, 4);
      return f;
    }
    double d;
    std::memcpy(&d, buf, 8);
    return d;
  }
  if (type == 'U') {
    std::uint64_t u = 0;
    std::memcpy(&u, buf, static_cast<size_t>(size));  // little-endian host assumed after swap
    return static_cast<double>(u);
  }
  std::int64_t v = 0;
  std::memcpy(&v, buf, static_cast<size_t>(size));
  const int shift = 64 - 8 * size;
  v = (v << shift) >> shift;  // sign-extend
  return static_cast<double>(v);
}

void append_float(std::string& s, float f, bool swap) {
  unsigned char b[4];
  std::memcpy(b, &f, 4);
  if (swap) std::reverse(b, b + 4);
  s.append(reinterpret_cast<const char*>(b), 4);
}

}  // namespace saga::world::detail
