#include "saga/mapping/local_esdf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "saga/core/error.hpp"

namespace saga::mapping {

void distance_transform_1d(const float* f, float* out, int n, int stride, std::vector<int>& v, std::vector<float>& z) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  v.resize(static_cast<size_t>(n));
  z.resize(static_cast<size_t>(n) + 1);
  int k = -1;
  for (int q = 0; q < n; ++q) {
    const float fq = f[static_cast<size_t>(q) * stride];
    if (fq == kInf) continue;  // no parabola
    float s = -kInf;
    while (k >= 0) {
      const int p = v[static_cast<size_t>(k)];
      const float fp = f[static_cast<size_t>(p) * stride];
      s = ((fq + static_cast<float>(q) * q) - (fp + static_cast<float>(p) * p)) / (2.0f * (q - p));
      if (s > z[static_cast<size_t>(k)]) break;
      --k;
    }
    ++k;
    v[static_cast<size_t>(k)] = q;
    z[static_cast<size_t>(k)] = k == 0 ? -kInf : s;
    z[static_cast<size_t>(k) + 1] = kInf;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) out[static_cast<size_t>(q) * stride] = kInf;
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[static_cast<size_t>(j) + 1] < q) ++j;
    const int p = v[static_cast<size_t>(j)];
    out[static_cast<size_t>(q) * stride] = static_cast<float>(q - p) * (q - p) + f[static_cast<size_t>(p) * stride];
  }
}

namespace {

// Squared distances (in cells) to the nearest cell where `source` is set, over an n-box, x-major.
std::vector<float> squared_distances(const std::vector<char>& source, const Eigen::Vector3i& n) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> a(source.size()), b(source.size());
  for (size_t i = 0; i < source.size(); ++i) a[i] = source[i] ? 0.0f : kInf;
  std::vector<int> v;
  std::vector<float> z;
  const int sx = n.y() * n.z(), sy = n.z();
  for (int x = 0; x < n.x(); ++x)  // along z
    for (int y = 0; y < n.y(); ++y) {
      const size_t o = static_cast<size_t>(x) * sx + static_cast<size_t>(y) * sy;
      distance_transform_1d(a.data() + o, b.data() + o, n.z(), 1, v, z);
    }
  for (int x = 0; x < n.x(); ++x)  // along y
    for (int zz = 0; zz < n.z(); ++zz) {
      const size_t o = static_cast<size_t>(x) * sx + zz;
      distance_transform_1d(b.data() + o, a.data() + o, n.y(), sy, v, z);
    }
  for (int y = 0; y < n.y(); ++y)  // along x
    for (int zz = 0; zz < n.z(); ++zz) {
      const size_t o = static_cast<size_t>(y) * sy + zz;
      distance_transform_1d(a.data() + o, b.data() + o, n.x(), sx, v, z);
    }
  return b;
}

}  // namespace

void LocalEsdf::compute(const OccupancyMap& map, const world::Aabb* region, double cap_m) {
  if (!(cap_m > 0) || !std::isfinite(cap_m)) throw error("ESDF cap must be > 0 m, got ", cap_m);
  resolution_ = map.config().resolution_m;
  cap_ = cap_m;
  Cell lo = map.box_min(), hi = map.box_min() + map.dims() - Cell::Ones();
  if (region != nullptr) {
    if (!region->min.allFinite() || !region->max.allFinite()) throw error("ESDF region must be finite");
    const Cell a = map.cell_of(region->min), b = map.cell_of(region->max);
    lo = lo.cwiseMax(a);
    hi = hi.cwiseMin(b);
  }
  if ((hi.array() < lo.array()).any()) throw error("ESDF region does not overlap the map's box");
  lo_ = lo;
  n_ = hi - lo + Cell::Ones();
  const size_t cells = static_cast<size_t>(n_.x()) * n_.y() * n_.z();
  std::vector<char> occupied(cells), free(cells);
  Cell c;
  size_t i = 0;
  bool any = false;
  for (c.x() = lo.x(); c.x() <= hi.x(); ++c.x())
    for (c.y() = lo.y(); c.y() <= hi.y(); ++c.y())
      for (c.z() = lo.z(); c.z() <= hi.z(); ++c.z(), ++i) {
        occupied[i] = map.occupied(c);
        free[i] = !occupied[i];
        any = any || occupied[i];
      }
  values_.assign(cells, static_cast<float>(cap_));
  if (!any) return;
  const std::vector<float> to_occupied = squared_distances(occupied, n_), to_free = squared_distances(free, n_);
  for (size_t k = 0; k < cells; ++k) {
    const double d = occupied[k] ? -std::sqrt(static_cast<double>(to_free[k])) : std::sqrt(static_cast<double>(to_occupied[k]));
    values_[k] = static_cast<float>(std::clamp(d * resolution_, -cap_, cap_));
  }
}

double LocalEsdf::at(const Cell& c) const {
  const Cell r = c - lo_;
  if ((r.array() < 0).any() || (r.array() >= n_.array()).any()) return cap_;
  return values_[(static_cast<size_t>(r.x()) * n_.y() + r.y()) * n_.z() + r.z()];
}

double LocalEsdf::distance(const Vec3& p, Vec3* gradient) const {
  if (values_.empty()) throw error("ESDF: compute() first");
  if (!p.allFinite()) throw error("ESDF: the point must be finite, got (", p.transpose(), ")");
  // In cell units from the first centre, clamped to the region.
  int idx[3];
  double f[3];
  bool clamped[3];
  for (int k = 0; k < 3; ++k) {
    const double g = p(k) / resolution_ - 0.5 - lo_(k);
    const double x = std::clamp(g, 0.0, static_cast<double>(n_(k) - 1));
    clamped[k] = x != g;
    idx[k] = std::min(static_cast<int>(std::floor(x)), std::max(0, n_(k) - 2));
    f[k] = n_(k) > 1 ? x - idx[k] : 0.0;
  }
  double v[2][2][2];
  for (int dx = 0; dx < 2; ++dx)
    for (int dy = 0; dy < 2; ++dy)
      for (int dz = 0; dz < 2; ++dz)
        v[dx][dy][dz] = at(lo_ + Cell(idx[0] + std::min(dx, n_.x() - 1), idx[1] + std::min(dy, n_.y() - 1),
                                      idx[2] + std::min(dz, n_.z() - 1)));
  const double fx = f[0], fy = f[1], fz = f[2];
  const auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  double c00 = lerp(v[0][0][0], v[1][0][0], fx), c10 = lerp(v[0][1][0], v[1][1][0], fx);
  double c01 = lerp(v[0][0][1], v[1][0][1], fx), c11 = lerp(v[0][1][1], v[1][1][1], fx);
  const double c0 = lerp(c00, c10, fy), c1 = lerp(c01, c11, fy);
  if (gradient) {
    const double gx = lerp(lerp(v[1][0][0] - v[0][0][0], v[1][1][0] - v[0][1][0], fy),
                           lerp(v[1][0][1] - v[0][0][1], v[1][1][1] - v[0][1][1], fy), fz);
    const double gy = lerp(c10 - c00, c11 - c01, fz);
    const double gz = c1 - c0;
    *gradient = Vec3(clamped[0] ? 0.0 : gx, clamped[1] ? 0.0 : gy, clamped[2] ? 0.0 : gz) / resolution_;
  }
  return lerp(c0, c1, fz);
}

}  // namespace saga::mapping
