#include "saga/world/point_cloud_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/world/map_io.hpp"

namespace saga::world {

namespace {

// Reads one header line starting at pos; returns false at the end of the data.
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

}  // namespace

PointCloud read_pcd(const std::string& path) {
  const std::string data = read_file(path, "PCD file");
  size_t pos = 0;
  std::string line;
  std::vector<std::string> fields, types;
  std::vector<int> sizes, counts;
  long long width = -1, height = 1, points = -1;
  std::string encoding;
  while (encoding.empty()) {
    if (!next_line(data, pos, line)) throw error("PCD file '", path, "': header ends before a DATA line");
    const auto tok = split(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string& key = tok[0];
    const std::vector<std::string> rest(tok.begin() + 1, tok.end());
    try {
      if (key == "FIELDS") fields = rest;
      else if (key == "SIZE") for (auto& t : rest) sizes.push_back(std::stoi(t));
      else if (key == "TYPE") types = rest;
      else if (key == "COUNT") for (auto& t : rest) counts.push_back(std::stoi(t));
      else if (key == "WIDTH") width = std::stoll(rest.at(0));
      else if (key == "HEIGHT") height = std::stoll(rest.at(0));
      else if (key == "POINTS") points = std::stoll(rest.at(0));
      else if (key == "DATA") encoding = rest.at(0);
      else if (key != "VERSION" && key != "VIEWPOINT")
        throw error("PCD file '", path, "': unknown header line '", line, "'");
    } catch (const std::logic_error&) {
      throw error("PCD file '", path, "': malformed header line '", line, "'");
    }
  }
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size())
    throw error("PCD file '", path, "': FIELDS, SIZE, TYPE and COUNT must list the same number of entries");
  if (points < 0) points = width * height;
  if (points < 0 || (width >= 0 && width * height != points))
    throw error("PCD file '", path, "': POINTS ", points, " does not match WIDTH x HEIGHT ", width, " x ", height);
  int xyz_col[3] = {-1, -1, -1}, xyz_off[3] = {0, 0, 0};
  int stride = 0, columns = 0;
  std::vector<int> col_of_field(fields.size()), off_of_field(fields.size());
  for (size_t f = 0; f < fields.size(); ++f) {
    if (sizes[f] != 1 && sizes[f] != 2 && sizes[f] != 4 && sizes[f] != 8)
      throw error("PCD file '", path, "': field '", fields[f], "' has size ", sizes[f], " (expected 1, 2, 4 or 8)");
    col_of_field[f] = columns;
    off_of_field[f] = stride;
    for (int k = 0; k < 3; ++k) {
      if (fields[f] == std::string(1, "xyz"[k])) {
        if (types[f] != "F") throw error("PCD file '", path, "': field ", fields[f], " must have TYPE F");
        xyz_col[k] = columns;
        xyz_off[k] = stride;
      }
    }
    stride += sizes[f] * counts[f];
    columns += counts[f];
  }
  for (int k = 0; k < 3; ++k)
    if (xyz_col[k] < 0) throw error("PCD file '", path, "': no field '", "xyz"[k], "' (FIELDS lists ", fields.size(), " fields)");
  auto field_of_offset = [&](int off) {
    for (size_t f = 0; f < fields.size(); ++f)
      if (off_of_field[f] == off) return f;
    return size_t{0};
  };

  PointCloud cloud;
  cloud.reserve(static_cast<size_t>(points));
  auto push = [&](double x, double y, double z) {
    if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z))
      cloud.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  };
  const bool swap = !host_is_little_endian();
  if (encoding == "ascii") {
    for (long long i = 0; i < points; ++i) {
      if (!next_line(data, pos, line))
        throw error("PCD file '", path, "': truncated, ", i, " of ", points, " points present");
      const auto tok = split(line);
      if (static_cast<int>(tok.size()) != columns)
        throw error("PCD file '", path, "': point ", i, " has ", tok.size(), " values, expected ", columns);
      double v[3];
      for (int k = 0; k < 3; ++k) {
        const std::string& t = tok[static_cast<size_t>(xyz_col[k])];
        char* end = nullptr;
        v[k] = std::strtod(t.c_str(), &end);
        if (end == t.c_str()) throw error("PCD file '", path, "': point ", i, ": '", t, "' is not a number");
      }
      push(v[0], v[1], v[2]);
    }
  } else if (encoding == "binary") {
    const size_t need = static_cast<size_t>(points) * static_cast<size_t>(stride);
    if (data.size() - pos < need)
      throw error("PCD file '", path, "': truncated, ", data.size() - pos, " bytes of binary data, expected ", need);
    const auto* base = reinterpret_cast<const unsigned char*>(data.data() + pos);
    for (long long i = 0; i < points; ++i) {
      const unsigned char* p = base + static_cast<size_t>(i) * stride;
      double v[3];
      for (int k = 0; k < 3; ++k) {
        const size_t f = field_of_offset(xyz_off[k]);
        v[k] = read_scalar(p + xyz_off[k], 'F', sizes[f], swap);
      }
      push(v[0], v[1], v[2]);
    }
  } else if (encoding == "binary_compressed") {
    if (data.size() - pos < 8) throw error("PCD file '", path, "': truncated before the compressed sizes");
    std::uint32_t csize, usize;
    std::memcpy(&csize, data.data() + pos, 4);
    std::memcpy(&usize, data.data() + pos + 4, 4);
    if (data.size() - pos - 8 < csize)
      throw error("PCD file '", path, "': truncated, compressed data needs ", csize, " bytes");
    if (usize != static_cast<size_t>(points) * stride)
      throw error("PCD file '", path, "': uncompressed size ", usize, " does not match ", points, " points of ", stride, " bytes");
    const std::string raw = lzf_decompress(reinterpret_cast<const unsigned char*>(data.data() + pos + 8), csize, usize, path);
    // Column-major: each field's values for all points, one field after another.
    for (long long i = 0; i < points; ++i) {
      double v[3];
      for (int k = 0; k < 3; ++k) {
        const size_t f = field_of_offset(xyz_off[k]);
        const size_t off = static_cast<size_t>(off_of_field[f]) * points + static_cast<size_t>(i) * sizes[f] * counts[f];
        v[k] = read_scalar(reinterpret_cast<const unsigned char*>(raw.data()) + off, 'F', sizes[f], swap);
      }
      push(v[0], v[1], v[2]);
    }
  } else {
    throw error("PCD file '", path, "': DATA '", encoding, "' (expected ascii, binary or binary_compressed)");
  }
  if (cloud.empty()) throw error("PCD file '", path, "' holds no finite points");
  return cloud;
}

namespace {

struct PlyProperty {
  std::string name;
  std::string type;       // scalar type, or the item type of a list
  std::string count_type; // non-empty for list properties
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> props;
};

int ply_size(const std::string& t, const std::string& path) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  throw error("PLY file '", path, "': unknown property type '", t, "'");
}

char ply_kind(const std::string& t) {
  if (t == "float" || t == "float32" || t == "double" || t == "float64") return 'F';
  if (t[0] == 'u') return 'U';
  return 'I';
}

}  // namespace

PointCloud read_ply(const std::string& path) {
  const std::string data = read_file(path, "PLY file");
  size_t pos = 0;
  std::string line;
  if (!next_line(data, pos, line) || line != "ply") throw error("PLY file '", path, "': does not start with 'ply'");
  std::string format;
  std::vector<PlyElement> elements;
  while (true) {
    if (!next_line(data, pos, line)) throw error("PLY file '", path, "': header has no end_header");
    const auto tok = split(line);
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") break;
    if (tok[0] == "format" && tok.size() >= 2) {
      format = tok[1];
    } else if (tok[0] == "element" && tok.size() == 3) {
      PlyElement e;
      e.name = tok[1];
      try {
        e.count = std::stoll(tok[2]);
      } catch (const std::logic_error&) {
        throw error("PLY file '", path, "': bad element count in '", line, "'");
      }
      elements.push_back(e);
    } else if (tok[0] == "property" && !elements.empty()) {
      if (tok.size() == 3) elements.back().props.push_back({tok[2], tok[1], ""});
      else if (tok.size() == 5 && tok[1] == "list") elements.back().props.push_back({tok[4], tok[3], tok[2]});
      else throw error("PLY file '", path, "': malformed line '", line, "'");
    } else {
      throw error("PLY file '", path, "': unexpected header line '", line, "'");
    }
  }
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
    throw error("PLY file '", path, "': format '", format, "' (expected ascii, binary_little_endian or binary_big_endian)");
  const bool swap = (format == "binary_big_endian") == host_is_little_endian();
  PointCloud cloud;
  for (const auto& e : elements) {
    const bool is_vertex = e.name == "vertex";
    int xyz[3] = {-1, -1, -1};
    for (size_t p = 0; p < e.props.size(); ++p)
      for (int k = 0; k < 3; ++k)
        if (e.props[p].name == std::string(1, "xyz"[k]) && e.props[p].count_type.empty()) xyz[k] = static_cast<int>(p);
    if (is_vertex)
      for (int k = 0; k < 3; ++k)
        if (xyz[k] < 0) throw error("PLY file '", path, "': vertex element has no scalar property '", "xyz"[k], "'");
    for (long long i = 0; i < e.count; ++i) {
      double v[3] = {0, 0, 0};
      if (format == "ascii") {
        if (!next_line(data, pos, line))
          throw error("PLY file '", path, "': truncated in element '", e.name, "' at item ", i, " of ", e.count);
        if (!is_vertex) continue;
        const auto tok = split(line);
        size_t t = 0;
        for (size_t p = 0; p < e.props.size(); ++p) {
          if (!e.props[p].count_type.empty()) break;  // lists after xyz do not matter here
          if (t >= tok.size()) throw error("PLY file '", path, "': vertex ", i, " has too few values");
          for (int k = 0; k < 3; ++k) {
            if (static_cast<int>(p) == xyz[k]) {
              char* end = nullptr;
              v[k] = std::strtod(tok[t].c_str(), &end);
              if (end == tok[t].c_str()) throw error("PLY file '", path, "': vertex ", i, ": '", tok[t], "' is not a number");
            }
          }
          ++t;
        }
      } else {
        for (size_t p = 0; p < e.props.size(); ++p) {
          const auto& prop = e.props[p];
          if (!prop.count_type.empty()) {
            const int cs = ply_size(prop.count_type, path);
            if (pos + cs > data.size()) throw error("PLY file '", path, "': truncated in element '", e.name, "'");
            const auto n = static_cast<long long>(read_scalar(reinterpret_cast<const unsigned char*>(data.data() + pos), ply_kind(prop.count_type), cs, swap));
            pos += static_cast<size_t>(cs);
            const size_t skip = static_cast<size_t>(n) * ply_size(prop.type, path);
            if (n < 0 || pos + skip > data.size()) throw error("PLY file '", path, "': truncated in element '", e.name, "'");
            pos += skip;
            continue;
          }
          const int s = ply_size(prop.type, path);
          if (pos + s > data.size())
            throw error("PLY file '", path, "': truncated in element '", e.name, "' at item ", i, " of ", e.count);
          for (int k = 0; k < 3; ++k)
            if (is_vertex && static_cast<int>(p) == xyz[k])
              v[k] = read_scalar(reinterpret_cast<const unsigned char*>(data.data() + pos), ply_kind(prop.type), s, swap);
          pos += static_cast<size_t>(s);
        }
      }
      if (is_vertex && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))
        cloud.emplace_back(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
    }
    if (is_vertex) break;  // only the vertices are needed
  }
  if (cloud.empty()) throw error("PLY file '", path, "' holds no finite vertices");
  return cloud;
}

PointCloud read_point_cloud(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext == ".pcd") return read_pcd(path);
  if (ext == ".ply") return read_ply(path);
  throw error("point cloud '", path, "': unknown extension '", ext, "' (expected .pcd or .ply)");
}

namespace {
void append_float(std::string& s, float f, bool swap) {
  unsigned char b[4];
  std::memcpy(b, &f, 4);
  if (swap) std::reverse(b, b + 4);
  s.append(reinterpret_cast<const char*>(b), 4);
}
}  // namespace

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

void write_ply(const PointCloud& cloud, const std::string& path, PlyEncoding encoding) {
  std::ostringstream h;
  const char* fmt = encoding == PlyEncoding::kAscii ? "ascii"
                    : encoding == PlyEncoding::kBinaryLittleEndian ? "binary_little_endian"
                                                                    : "binary_big_endian";
  h << "ply\nformat " << fmt << " 1.0\ncomment written by saga\nelement vertex " << cloud.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  std::string s = h.str();
  if (encoding == PlyEncoding::kAscii) {
    std::ostringstream body;
    body.precision(9);
    for (const auto& p : cloud) body << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    s += body.str();
  } else {
    const bool swap = (encoding == PlyEncoding::kBinaryBigEndian) == host_is_little_endian();
    for (const auto& p : cloud)
      for (int k = 0; k < 3; ++k) append_float(s, p(k), swap);
  }
  write_file_atomically(path, s);
}

}  // namespace saga::world
