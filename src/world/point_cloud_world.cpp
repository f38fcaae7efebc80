#include "saga/world/point_cloud_world.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::world {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

struct CloudAdaptor {
  const PointCloud* points;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i](static_cast<int>(dim)); }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
}  // namespace

struct PointCloudWorld::Tree {
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>,
                                                    CloudAdaptor, 3, size_t>;
  CloudAdaptor adaptor;
  Index index;
  explicit Tree(const PointCloud* pts) : adaptor{pts}, index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    index.buildIndex();
  }
};

namespace {
constexpr double kMaxVoxels = 1u << 30;  // one byte each: 1 GiB of occupancy at most
}  // namespace

PointCloudWorld::PointCloudWorld(PointCloud points, double voxel_m, bool ground)
    : points_(std::move(points)), ground_(ground), voxel_(voxel_m) {
  if (points_.empty()) throw error("point cloud world needs at least one point");
  if (!(voxel_m > 0.0)) throw error("voxel size must be > 0 m, got ", voxel_m);
  Eigen::Vector3f lo = points_[0], hi = points_[0];
  for (const auto& p : points_) {
    if (!p.allFinite()) throw error("point cloud holds a non-finite point");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bounds_ = {lo.cast<double>(), hi.cast<double>()};
  if (ground_) bounds_.min.z() = std::min(bounds_.min.z(), 0.0);
  tree_ = std::make_unique<Tree>(&points_);
  // Voxel map over the cloud's bounds, one voxel of padding.
  const Vec3 origin = lo.cast<double>() - Vec3::Constant(voxel_);
  const Vec3 extent = hi.cast<double>() + Vec3::Constant(voxel_) - origin;
  // Sizes in double first: one stray far point or a tiny voxel must be refused, not overflow int.
  const Vec3 per_axis = (extent / voxel_).array().ceil().max(1.0);
  const double cells = per_axis.prod();
  if (!(cells <= kMaxVoxels))
    throw error("point cloud spans ", extent.transpose(), " m: ", cells, " voxels of ", voxel_, " m is more than ",
                kMaxVoxels, " (use a coarser voxel size, or crop the cloud)");
  dims_ = per_axis.cast<int>();
  voxels_.assign(static_cast<size_t>(cells), 0);
  voxel_origin_ = origin;
  for (const auto& p : points_) {
    const Eigen::Vector3i c = ((p.cast<double>() - origin) / voxel_).array().floor().cast<int>();
    voxels_[(static_cast<size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x()] = 1;
  }
}

PointCloudWorld::~PointCloudWorld() = default;

double PointCloudWorld::distance(const Vec3& p) const {
  const float q[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
  size_t idx = 0;
  float d2 = 0.0f;
  tree_->index.knnSearch(q, 1, &idx, &d2);
  double best = (points_[idx].cast<double>() - p).norm();
  if (ground_) best = std::min(best, p.z());
  return best;
}

double PointCloudWorld::distance_brute_force(const Vec3& p) const {
  double best = ground_ ? p.z() : kInf;
  for (const auto& q : points_) best = std::min(best, (q.cast<double>() - p).norm());
  return best;
}

bool PointCloudWorld::occupied(const Vec3& p) const {
  const Eigen::Vector3i c = ((p - voxel_origin_) / voxel_).array().floor().cast<int>();
  if ((c.array() < 0).any() || (c.array() >= dims_.array()).any()) return false;
  return voxels_[(static_cast<size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x()] != 0;
}

std::optional<double> PointCloudWorld::raycast(const Vec3& o, const Vec3& d, double t_max) const {
  double best = t_max;
  const bool hit = ground_ && ground_hit(o, d, best);
  const Aabb grid{voxel_origin_, voxel_origin_ + voxel_ * dims_.cast<double>()};
  const auto span = ray_box(grid, o, d, 0.0, best);
  if (!span) return hit ? std::optional<double>(best) : std::nullopt;
  double t = span->first;
  const Vec3 entry = o + t * d;
  Eigen::Vector3i c;
  Eigen::Vector3i step;
  Vec3 t_next, t_delta;
  for (int k = 0; k < 3; ++k) {
    c(k) = std::clamp(static_cast<int>(std::floor((entry(k) - voxel_origin_(k)) / voxel_)), 0, dims_(k) - 1);
    step(k) = d(k) > 0 ? 1 : -1;
    if (std::abs(d(k)) > 0) {
      t_delta(k) = voxel_ / std::abs(d(k));
      t_next(k) = (voxel_origin_(k) + (c(k) + (step(k) > 0)) * voxel_ - o(k)) / d(k);
    } else {
      t_delta(k) = kInf;
      t_next(k) = kInf;
    }
  }
  while (t < best) {
    if (voxels_[(static_cast<size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x()]) {
      if (t > 0.0) return t;
    }
    int axis = 0;
    if (t_next(1) < t_next(axis)) axis = 1;
    if (t_next(2) < t_next(axis)) axis = 2;
    t = t_next(axis);
    t_next(axis) += t_delta(axis);
    c(axis) += step(axis);
    if (c(axis) < 0 || c(axis) >= dims_(axis)) break;
  }
  return hit ? std::optional<double>(best) : std::nullopt;
}

PointCloud sample_surface_points(const GeometricWorld& world, double spacing) {
  if (!(spacing > 0.0)) throw error("surface sampling spacing must be > 0 m, got ", spacing);
  PointCloud cloud;
  for (const auto& o : world.spec().obstacles) {
    if (const auto* c = std::get_if<Cylinder>(&o)) {
      const Vec3 axis = c->top - c->base;
      const double h = axis.norm();
      const Vec3 u = axis / h;
      const Vec3 e1 = u.unitOrthogonal(), e2 = u.cross(e1);
      if (!(h > 0.0)) continue;  // a cylinder of no height has no side to sample
      const double na_d = std::ceil(2 * kPi * c->radius / spacing), nh_d = std::ceil(h / spacing);
      if (!(na_d * nh_d <= 1e8))
        throw error("surface sampling: a cylinder of radius ", c->radius, " m and height ", h, " m at ", spacing,
                    " m spacing is more than 1e8 points (use a coarser spacing)");
      const int na = std::max(8, static_cast<int>(na_d));
      const int nh = std::max(1, static_cast<int>(nh_d));
      for (int k = 0; k <= nh; ++k)
        for (int a = 0; a < na; ++a) {
          const double th = 2 * kPi * a / na;
          const Vec3 p = c->base + (h * k / nh) * u + c->radius * (std::cos(th) * e1 + std::sin(th) * e2);
          if (p.z() >= 0.0) cloud.push_back(p.cast<float>());
        }
    } else {
      // Boxes and rings: points of the obstacle's bounding lattice that lie on its surface.
      const Aabb b = bounds(o);
      for (double z = b.min.z(); z <= b.max.z(); z += spacing)
        for (double y = b.min.y(); y <= b.max.y(); y += spacing)
          for (double x = b.min.x(); x <= b.max.x(); x += spacing) {
            const Vec3 p(x, y, z);
            if (std::abs(signed_distance(o, p)) <= 0.5 * spacing && z >= 0.0) cloud.push_back(p.cast<float>());
          }
    }
  }
  return cloud;
}

}  // namespace saga::world
