#include "saga/world/geometric_world.hpp"

#include <algorithm>
#include <optional>
#include <cmath>
#include <limits>

#include "saga/core/error.hpp"

namespace saga::world {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

GeometricWorld::GeometricWorld(MapSpec spec, const GridIndexConfig& index) : spec_(std::move(spec)) {
  spec_.validate();
  if (!(index.cell_size_m > 0.0)) throw error("grid index cell_size_m must be > 0, got ", index.cell_size_m);
  cell_ = index.cell_size_m;
  Aabb extent = spec_.bounds;
  obstacle_bounds_.reserve(spec_.obstacles.size());
  for (const auto& o : spec_.obstacles) {
    obstacle_bounds_.push_back(world::bounds(o));
    extent.min = extent.min.cwiseMin(obstacle_bounds_.back().min);
    extent.max = extent.max.cwiseMax(obstacle_bounds_.back().max);
  }
  x0_ = extent.min.x();
  y0_ = extent.min.y();
  // The cell counts in double first: an obstacle 1e17 m away must be refused, not overflow int.
  const double nx = std::max(1.0, std::ceil((extent.max.x() - x0_) / cell_));
  const double ny = std::max(1.0, std::ceil((extent.max.y() - y0_) / cell_));
  if (!(nx * ny <= 5e7))
    throw error("map extent ", extent.max.x() - x0_, " x ", extent.max.y() - y0_, " m (obstacles included) is too large for a ",
                cell_, " m grid index (at most 5e7 cells)");
  nx_ = static_cast<int>(nx);
  ny_ = static_cast<int>(ny);

  // Counting sort into compressed rows.
  std::vector<int> counts(static_cast<size_t>(nx_) * ny_ + 1, 0);
  for (const auto& b : obstacle_bounds_) {
    const CellRange r = cells_of(b);
    for (int j = r.j0; j <= r.j1; ++j)
      for (int i = r.i0; i <= r.i1; ++i) ++counts[static_cast<size_t>(j) * nx_ + i + 1];
  }
  for (size_t c = 1; c < counts.size(); ++c) counts[c] += counts[c - 1];
  cell_start_ = counts;
  items_.assign(static_cast<size_t>(counts.back()), 0);
  for (int o = 0; o < static_cast<int>(obstacle_bounds_.size()); ++o) {
    const CellRange r = cells_of(obstacle_bounds_[o]);
    for (int j = r.j0; j <= r.j1; ++j)
      for (int i = r.i0; i <= r.i1; ++i) items_[counts[static_cast<size_t>(j) * nx_ + i]++] = o;
  }
}

namespace {
// The grid cell of a coordinate, clamped to [0, n) before it becomes an int (a point 1e12 m away
// has no int cell).
int clamped_cell(double v, double origin, double cell, int n) {
  return static_cast<int>(std::clamp(std::floor((v - origin) / cell), 0.0, static_cast<double>(n - 1)));
}
}  // namespace

GeometricWorld::CellRange GeometricWorld::cells_of(const Aabb& b) const {
  auto ci = [&](double x) { return clamped_cell(x, x0_, cell_, nx_); };
  auto cj = [&](double y) { return clamped_cell(y, y0_, cell_, ny_); };
  return {ci(b.min.x()), ci(b.max.x()), cj(b.min.y()), cj(b.max.y())};
}

double GeometricWorld::distance(const Vec3& p) const { return nearest_obstacle(p, spec_.ground ? p.z() : kInf); }

double GeometricWorld::obstacle_distance(const Vec3& p) const { return nearest_obstacle(p, kInf); }

double GeometricWorld::nearest_obstacle(const Vec3& p, double best) const {
  const double fi = std::floor((p.x() - x0_) / cell_), fj = std::floor((p.y() - y0_) / cell_);
  if (!(fi >= 0 && fi < nx_ && fj >= 0 && fj < ny_)) {
    // Outside the grid the rings would grow with the distance (a point 1e6 cells away, a hang):
    // every obstacle instead. The minimum is the same.
    for (const auto& o : spec_.obstacles) best = std::min(best, world::signed_distance(o, p));
    return best;
  }
  const int ci = static_cast<int>(fi), cj = static_cast<int>(fj);
  const int kmax = std::max({std::abs(ci), std::abs(ci - (nx_ - 1)), std::abs(cj), std::abs(cj - (ny_ - 1))});
  auto visit = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return;
    const size_t c = static_cast<size_t>(j) * nx_ + i;
    for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      const int o = items_[k];
      // The box distance bounds the obstacle's distance from below: skip what cannot win.
      // (Inside the box the bound is 0 and says nothing: the point may be inside the obstacle.)
      const double lower = obstacle_bounds_[o].distance(p);
      if (lower > 0.0 && lower >= best) continue;
      best = std::min(best, world::signed_distance(spec_.obstacles[o], p));
    }
  };
  for (int k = 0; k <= kmax; ++k) {
    if (k > 0) {
      // Everything in rings >= k lies outside the square of cells [ci-k+1, ci+k-1]^2.
      const double xlo = x0_ + (ci - k + 1) * cell_, xhi = x0_ + (ci + k) * cell_;
      const double ylo = y0_ + (cj - k + 1) * cell_, yhi = y0_ + (cj + k) * cell_;
      const double bound = std::min({p.x() - xlo, xhi - p.x(), p.y() - ylo, yhi - p.y()});
      if (best <= bound) break;
      for (int i = ci - k; i <= ci + k; ++i) {
        visit(i, cj - k);
        visit(i, cj + k);
      }
      for (int j = cj - k + 1; j <= cj + k - 1; ++j) {
        visit(ci - k, j);
        visit(ci + k, j);
      }
    } else {
      visit(ci, cj);
    }
  }
  return best;
}

std::optional<double> GeometricWorld::raycast(const Vec3& o, const Vec3& d, double t_max) const {
  double best = t_max;
  bool hit = spec_.ground && ground_hit(o, d, best);
  // Clip the ray's x-y projection to the grid rectangle.
  const Aabb rect{Vec3(x0_, y0_, -kInf), Vec3(x0_ + nx_ * cell_, y0_ + ny_ * cell_, kInf)};
  const auto span = ray_box(rect, o, Vec3(d.x(), d.y(), 0.0), 0.0, best);
  if (!span) return hit ? std::optional<double>(best) : std::nullopt;
  const double t_end = span->second;
  const Vec3 start = o + span->first * d;
  int i = clamped_cell(start.x(), x0_, cell_, nx_);
  int j = clamped_cell(start.y(), y0_, cell_, ny_);
  const int step_i = d.x() > 0 ? 1 : -1, step_j = d.y() > 0 ? 1 : -1;
  const double dtx = std::abs(d.x()) > 0 ? cell_ / std::abs(d.x()) : kInf;
  const double dty = std::abs(d.y()) > 0 ? cell_ / std::abs(d.y()) : kInf;
  double tx = std::abs(d.x()) > 0 ? (x0_ + (i + (step_i > 0)) * cell_ - o.x()) / d.x() : kInf;
  double ty = std::abs(d.y()) > 0 ? (y0_ + (j + (step_j > 0)) * cell_ - o.y()) / d.y() : kInf;
  while (true) {
    const size_t c = static_cast<size_t>(j) * nx_ + i;
    for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      if (auto th = world::intersect(spec_.obstacles[items_[k]], o, d, 0.0, best)) {
        best = *th;
        hit = true;
      }
    }
    const double t_exit = std::min(tx, ty);
    if (best <= t_exit || t_exit >= t_end) break;
    if (tx < ty) {
      i += step_i;
      tx += dtx;
    } else {
      j += step_j;
      ty += dty;
    }
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) break;
  }
  return hit ? std::optional<double>(best) : std::nullopt;
}

double GeometricWorld::distance_brute_force(const Vec3& p) const {
  return std::min(spec_.ground ? p.z() : kInf, obstacle_distance_brute_force(p));
}

double GeometricWorld::obstacle_distance_brute_force(const Vec3& p) const {
  double best = kInf;
  for (const auto& o : spec_.obstacles) best = std::min(best, world::signed_distance(o, p));
  return best;
}

std::optional<double> GeometricWorld::raycast_brute_force(const Vec3& o, const Vec3& d, double t_max) const {
  double best = t_max;
  bool hit = spec_.ground && ground_hit(o, d, best);
  for (const auto& ob : spec_.obstacles) {
    if (auto th = world::intersect(ob, o, d, 0.0, best)) {
      best = *th;
      hit = true;
    }
  }
  return hit ? std::optional<double>(best) : std::nullopt;
}

void GeometricWorld::gather(double x, double y, double radius, std::vector<int>& out) const {
  out.clear();
  const Aabb disc{Vec3(x - radius, y - radius, 0), Vec3(x + radius, y + radius, 0)};
  const CellRange r = cells_of(disc);
  std::vector<char> seen(spec_.obstacles.size(), 0);
  for (int j = r.j0; j <= r.j1; ++j) {
    for (int i = r.i0; i <= r.i1; ++i) {
      const size_t c = static_cast<size_t>(j) * nx_ + i;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const int o = items_[k];
        if (seen[o]) continue;
        seen[o] = 1;
        const Aabb& b = obstacle_bounds_[o];
        const double dx = std::max({b.min.x() - x, 0.0, x - b.max.x()});
        const double dy = std::max({b.min.y() - y, 0.0, y - b.max.y()});
        if (dx * dx + dy * dy <= radius * radius) out.push_back(o);
      }
    }
  }
}

namespace {

// The pixels an obstacle can cover, and how near it can come.
struct Footprint {
  int obstacle, u0, u1, v0, v1;
  double z_min;  // lower bound of the z-depth of any point of the obstacle
};

// The footprint of box `b` in `view`, or nullopt when nothing of it is in front of the camera
// nearer than `far`. The box is clipped to the half space in front of the camera: the corners in
// front plus the points where its edges cross the near plane. z is linear, so the smallest z of
// these points bounds the z-depth of everything inside the box.
std::optional<Footprint> box_footprint(const Aabb& b, int obstacle, const PinholeView& view, const Mat3& R_ow,
                                       double far) {
  constexpr double kNear = 1e-3;
  static constexpr int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                        {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  const Vec3& o = view.origin;
  Vec3 c[8];
  for (int k = 0; k < 8; ++k) {
    const Vec3 w((k & 1) ? b.max.x() : b.min.x(), (k & 2) ? b.max.y() : b.min.y(), (k & 4) ? b.max.z() : b.min.z());
    c[k] = R_ow * (w - o);
  }
  double umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf, zmin = kInf;
  auto add = [&](const Vec3& q) {
    const double u = view.fx * q.x() / q.z() + view.cx, v = view.fy * q.y() / q.z() + view.cy;
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
    zmin = std::min(zmin, q.z());
  };
  bool any = false;
  for (const auto& q : c) {
    if (q.z() >= kNear) {
      add(q);
      any = true;
    }
  }
  for (const auto& e : kEdges) {
    const Vec3 &a = c[e[0]], &bb = c[e[1]];
    if ((a.z() < kNear) != (bb.z() < kNear)) {
      const double s = (kNear - a.z()) / (bb.z() - a.z());
      add(a + s * (bb - a));
      any = true;
    }
  }
  if (!any || zmin >= far) return std::nullopt;
  // Pixel u's ray passes through image coordinate u + 0.5; one pixel of slack on each side.
  Footprint f;
  f.obstacle = obstacle;
  f.u0 = std::max(0, static_cast<int>(std::ceil(std::max(umin, -1e6) - 0.5)) - 1);
  f.u1 = std::min(view.width - 1, static_cast<int>(std::floor(std::min(umax, 1e6) - 0.5)) + 1);
  f.v0 = std::max(0, static_cast<int>(std::ceil(std::max(vmin, -1e6) - 0.5)) - 1);
  f.v1 = std::min(view.height - 1, static_cast<int>(std::floor(std::min(vmax, 1e6) - 0.5)) + 1);
  f.z_min = zmin;
  if (f.u0 > f.u1 || f.v0 > f.v1) return std::nullopt;
  return f;
}

// The side of a vertical cylinder seen by a camera level with it (a cap can only be reached
// through the side): a 2-D ray-circle test with one constant per obstacle. False when the camera
// is inside the circle (the general test then decides).
bool rasterize_level_side(const Cylinder& cyl, const Footprint& f, const Vec3& o, const std::vector<Vec3>& dirs,
                          int W, std::vector<double>& buffer) {
  const double z0 = std::min(cyl.base.z(), cyl.top.z()), z1 = std::max(cyl.base.z(), cyl.top.z());
  const double ox = o.x() - cyl.base.x(), oy = o.y() - cyl.base.y();
  const double C = ox * ox + oy * oy - cyl.radius * cyl.radius;
  if (!(C > 0.0)) return false;
  for (int v = f.v0; v <= f.v1; ++v) {
    for (int u = f.u0; u <= f.u1; ++u) {
      const size_t k = static_cast<size_t>(v) * W + u;
      if (buffer[k] <= f.z_min) continue;
      const Vec3& d = dirs[k];
      const double A = d.x() * d.x() + d.y() * d.y();
      const double B = ox * d.x() + oy * d.y();
      if (B >= 0.0 || A <= 0.0) continue;  // moving away from the axis
      const double disc = B * B - A * C;
      if (disc < 0.0) continue;
      const double t = C / (-B + std::sqrt(disc));  // the nearer root, stably
      if (t > 0.0 && t < buffer[k]) {
        const double z = o.z() + t * d.z();
        if (z >= z0 && z <= z1) buffer[k] = t;
      }
    }
  }
  return true;
}

}  // namespace

void GeometricWorld::render_depth(const PinholeView& view, std::vector<float>& depth) const {
  const int W = view.width, H = view.height;
  const double far = view.max_depth_m;
  std::vector<double> buffer(static_cast<size_t>(W) * H, far);
  std::vector<Vec3> dirs(static_cast<size_t>(W) * H);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) dirs[static_cast<size_t>(v) * W + u] = view.direction(u, v);
  const Vec3& o = view.origin;
  if (spec_.ground && o.z() > 0.0) {
    for (size_t k = 0; k < dirs.size(); ++k) ground_hit(o, dirs[k], buffer[k]);
  }

  // The obstacles in reach (the farthest point a ray of z-depth `far` can reach: the longest,
  // corner ray), near to far, so that pixels already closer than an obstacle's nearest point skip
  // it at the cost of one comparison (occlusion culling).
  const double corner = Vec3((0.5 * W + std::abs(view.cx - 0.5 * W)) / view.fx,
                             (0.5 * H + std::abs(view.cy - 0.5 * H)) / view.fy, 1.0).norm();
  std::vector<int> candidates;
  gather(o.x(), o.y(), far * corner, candidates);
  const Mat3 R_ow = view.R_wo.transpose();
  std::vector<Footprint> visible;
  visible.reserve(candidates.size());
  for (int idx : candidates) {
    const Aabb& b = obstacle_bounds_[idx];
    if (b.distance(o) >= far * corner) continue;
    if (const auto f = box_footprint(b, idx, view, R_ow, far)) visible.push_back(*f);
  }
  std::sort(visible.begin(), visible.end(), [](const Footprint& a, const Footprint& b) {
    return a.z_min < b.z_min || (a.z_min == b.z_min && a.obstacle < b.obstacle);
  });
  for (const Footprint& f : visible) {
    const Obstacle& ob = spec_.obstacles[f.obstacle];
    const Cylinder* cyl = std::get_if<Cylinder>(&ob);
    const bool vertical = cyl && cyl->base.x() == cyl->top.x() && cyl->base.y() == cyl->top.y();
    if (vertical && o.z() >= std::min(cyl->base.z(), cyl->top.z()) && o.z() <= std::max(cyl->base.z(), cyl->top.z()) &&
        rasterize_level_side(*cyl, f, o, dirs, W, buffer))
      continue;
    for (int v = f.v0; v <= f.v1; ++v) {
      for (int u = f.u0; u <= f.u1; ++u) {
        const size_t k = static_cast<size_t>(v) * W + u;
        if (buffer[k] <= f.z_min) continue;
        if (auto t = world::intersect(ob, o, dirs[k], 0.0, buffer[k])) buffer[k] = *t;
      }
    }
  }
  depth.resize(buffer.size());
  for (size_t k = 0; k < buffer.size(); ++k)
    depth[k] = buffer[k] < far ? static_cast<float>(buffer[k]) : std::numeric_limits<float>::infinity();
}

void GeometricWorld::render_depth_per_ray(const PinholeView& view, std::vector<float>& depth) const {
  World::render_depth(view, depth);
}

}  // namespace saga::world
