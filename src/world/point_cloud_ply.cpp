// PLY (ascii, binary little and big endian) reading and writing, and the by-extension reader.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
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
      if (e.count < 0) throw error("PLY file '", path, "': negative element count in '", line, "'");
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
    // Every item takes at least one byte (a line, or a property): a count beyond the bytes left
    // is a lie, refused before a loop of 1e18 items; items of no property hold nothing to read.
    if (e.count > static_cast<long long>(data.size() - pos))
      throw error("PLY file '", path, "': element '", e.name, "' claims ", e.count, " items, more than the file holds");
    if (e.props.empty() && format != "ascii") continue;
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
            // The list's length bounded by the data before it becomes an integer (a wrong byte
            // order reads 2^60 here, and a double beyond long long has no integer).
            const double n = read_scalar(reinterpret_cast<const unsigned char*>(data.data() + pos), ply_kind(prop.count_type), cs, swap);
            pos += static_cast<size_t>(cs);
            if (!(n >= 0.0 && n <= static_cast<double>(data.size() - pos)))
              throw error("PLY file '", path, "': a list of ", n, " items in element '", e.name, "' overruns the file");
            const size_t skip = static_cast<size_t>(n) * static_cast<size_t>(ply_size(prop.type, path));
            if (pos + skip > data.size()) throw error("PLY file '", path, "': truncated in element '", e.name, "'");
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
