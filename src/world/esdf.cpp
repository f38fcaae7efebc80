#include "saga/world/esdf.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/core/parallel.hpp"
#include "saga/world/map_io.hpp"

namespace saga::world {

namespace {
constexpr char kMagic[8] = {'S', 'A', 'G', 'A', 'E', 'S', 'D', 'F'};

struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t reserved;
  std::int32_t dims[3];
  std::int32_t pad;
  double origin[3];
  double resolution;
  std::uint64_t count;
};
static_assert(sizeof(Header) == 72, "ESDF header layout");
}  // namespace

EsdfGrid::EsdfGrid(const Vec3& origin, double resolution, const Eigen::Vector3i& dims)
    : origin_(origin), resolution_(resolution), dims_(dims) {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) throw error("ESDF resolution must be > 0 m, got ", resolution);
  if ((dims.array() < 2).any()) throw error("ESDF needs at least 2 nodes per axis, got ", dims.transpose());
  const double n = static_cast<double>(dims.x()) * dims.y() * dims.z();
  if (n > 2e9) throw error("ESDF of ", dims.transpose(), " nodes is too large");
  data_.assign(static_cast<size_t>(n), 0.0f);
}

EsdfGrid EsdfGrid::build(const World& world, const EsdfConfig& config) {
  Aabb region = world.bounds();
  region.min -= Vec3(config.margin_m, config.margin_m, config.z_margin_m);
  region.max += Vec3(config.margin_m, config.margin_m, config.z_margin_m);
  return build(world, region, config);
}

EsdfGrid EsdfGrid::build(const World& world, const Aabb& region, const EsdfConfig& config) {
  const double res = config.resolution_m;
  if (!(res > 0.0)) throw error("ESDF resolution_m must be > 0, got ", res);
  Eigen::Vector3i dims;
  for (int k = 0; k < 3; ++k) dims(k) = static_cast<int>(std::floor((region.max(k) - region.min(k)) / res + 1e-9)) + 1;
  EsdfGrid grid(region.min, res, dims);
  // Slabs of constant y keep neighbouring queries close together (warm caches).
  parallel_for(dims.y(), config.threads, [&](int j, int) {
    for (int k = 0; k < dims.z(); ++k)
      for (int i = 0; i < dims.x(); ++i) grid.at(i, j, k) = static_cast<float>(std::min(world.distance(grid.node(i, j, k)), 1e4));
  });
  return grid;
}

DistanceSample EsdfGrid::sample(const Vec3& p) const {
  Vec3 g = (p - origin_) / resolution_;
  int idx[3];
  double f[3];
  for (int k = 0; k < 3; ++k) {
    const double x = std::clamp(g(k), 0.0, static_cast<double>(dims_(k) - 1));
    idx[k] = std::min(static_cast<int>(std::floor(x)), dims_(k) - 2);
    f[k] = x - idx[k];
  }
  double c[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) c[dx][dy][dz] = at(idx[0] + dx, idx[1] + dy, idx[2] + dz);
  const double fx = f[0], fy = f[1], fz = f[2];
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  const double c00 = lerp(c[0][0][0], c[1][0][0], fx), c10 = lerp(c[0][1][0], c[1][1][0], fx);
  const double c01 = lerp(c[0][0][1], c[1][0][1], fx), c11 = lerp(c[0][1][1], c[1][1][1], fx);
  const double c0 = lerp(c00, c10, fy), c1 = lerp(c01, c11, fy);
  DistanceSample s;
  s.distance = lerp(c0, c1, fz);
  // Derivatives of the trilinear interpolant (zero along an axis where p was clamped).
  const double dx0 = lerp(c[1][0][0] - c[0][0][0], c[1][1][0] - c[0][1][0], fy);
  const double dx1 = lerp(c[1][0][1] - c[0][0][1], c[1][1][1] - c[0][1][1], fy);
  s.gradient.x() = lerp(dx0, dx1, fz) / resolution_;
  s.gradient.y() = lerp(c10 - c00, c11 - c01, fz) / resolution_;
  s.gradient.z() = (c1 - c0) / resolution_;
  for (int k = 0; k < 3; ++k)
    if (g(k) < 0.0 || g(k) > dims_(k) - 1) s.gradient(k) = 0.0;
  return s;
}

void EsdfGrid::save(const std::string& path) const {
  Header h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kFormatVersion;
  for (int k = 0; k < 3; ++k) {
    h.dims[k] = dims_(k);
    h.origin[k] = origin_(k);
  }
  h.resolution = resolution_;
  h.count = data_.size();
  std::string bytes(sizeof(Header) + data_.size() * sizeof(float), '\0');
  std::memcpy(bytes.data(), &h, sizeof(Header));
  std::memcpy(bytes.data() + sizeof(Header), data_.data(), data_.size() * sizeof(float));
  write_file_atomically(path, bytes);
}

EsdfGrid EsdfGrid::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw error("ESDF file '", path, "' cannot be opened (does it exist?)");
  Header h{};
  in.read(reinterpret_cast<char*>(&h), sizeof(Header));
  if (in.gcount() != static_cast<std::streamsize>(sizeof(Header)))
    throw error("ESDF file '", path, "' is truncated: shorter than its ", sizeof(Header), "-byte header");
  if (std::memcmp(h.magic, kMagic, 8) != 0) throw error("ESDF file '", path, "' is not a saga ESDF (bad magic)");
  if (h.version != kFormatVersion)
    throw error("ESDF file '", path, "' has format version ", h.version, ", this build reads version ", kFormatVersion);
  const Eigen::Vector3i dims(h.dims[0], h.dims[1], h.dims[2]);
  EsdfGrid grid(Vec3(h.origin[0], h.origin[1], h.origin[2]), h.resolution, dims);
  if (h.count != grid.data_.size())
    throw error("ESDF file '", path, "': header says ", h.count, " values but dims ", dims.transpose(), " need ",
                grid.data_.size());
  in.read(reinterpret_cast<char*>(grid.data_.data()), static_cast<std::streamsize>(grid.data_.size() * sizeof(float)));
  if (in.gcount() != static_cast<std::streamsize>(grid.data_.size() * sizeof(float)))
    throw error("ESDF file '", path, "' is truncated: ", in.gcount(), " of ", grid.data_.size() * sizeof(float),
                " data bytes present");
  for (float v : grid.data_)
    if (!std::isfinite(v)) throw error("ESDF file '", path, "' holds a non-finite distance");
  return grid;
}

}  // namespace saga::world

namespace saga::world {
EsdfConfig read_esdf(const Config& config) {
  EsdfConfig c;
  SectionReader(config.section("esdf"), config.source() + ": esdf")
      .field("resolution_m", c.resolution_m)
      .field("margin_m", c.margin_m)
      .field("z_margin_m", c.z_margin_m)
      .field("threads", c.threads)
      .finish();
  if (!(c.resolution_m > 0.0)) throw error(config.source(), ": esdf.resolution_m must be > 0, got ", c.resolution_m);
  if (!(c.margin_m >= 0.0) || !(c.z_margin_m >= 0.0)) throw error(config.source(), ": esdf margins must be >= 0");
  return c;
}
}  // namespace saga::world
