#pragma once
// Obstacle primitives with exact signed distance and exact ray intersection.
// Ray directions need not be unit length: intersect() returns the ray parameter t of the first
// hit with t in (t_min, t_max), so with a direction whose optical-z component is 1 the returned
// t is the camera's z-depth.
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "saga/core/types.hpp"

namespace saga::world {

struct Aabb {
  Vec3 min = Vec3::Constant(0.0);
  Vec3 max = Vec3::Constant(0.0);

  bool contains(const Vec3& p) const { return (p.array() >= min.array()).all() && (p.array() <= max.array()).all(); }
  Aabb expanded(double margin) const { return {min.array() - margin, max.array() + margin}; }
  // Euclidean distance from p to the box (0 inside).
  double distance(const Vec3& p) const;
};

// Solid cylinder with flat caps around the segment base -> top. Pillars (vertical axis) and
// tree trunks (tilted axis) are both cylinders.
struct Cylinder {
  Vec3 base = Vec3::Zero();  // m, world: centre of the bottom cap
  Vec3 top = Vec3::Zero();   // m, world: centre of the top cap
  double radius = 0.0;       // m

  double signed_distance(const Vec3& p) const;
  std::optional<double> intersect(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const;
  Aabb bounds() const;
};

// Solid box rotated by yaw about its centre's vertical axis (walls).
struct Box {
  Vec3 center = Vec3::Zero();        // m, world
  Vec3 half_extent = Vec3::Zero();   // m, in the box frame
  double yaw_rad = 0.0;

  double signed_distance(const Vec3& p) const;
  std::optional<double> intersect(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const;
  Aabb bounds() const;
};

// A vertical ring: the tube of radius `tube_radius` around an ellipse in the vertical plane
// through `center` spanned by (cos yaw, sin yaw, 0) and z, with semi-axes `semi_axis_h` along the
// horizontal direction and `semi_axis_v` along z (the ellipses of the Ego/Fast-planner maps).
struct Ring {
  Vec3 center = Vec3::Zero();
  double yaw_rad = 0.0;
  double semi_axis_h = 1.0;  // m
  double semi_axis_v = 1.0;  // m
  double tube_radius = 0.1;  // m

  double signed_distance(const Vec3& p) const;
  // Sphere tracing on the exact distance, converged to 1e-9 m.
  std::optional<double> intersect(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const;
  Aabb bounds() const;
};

using Obstacle = std::variant<Cylinder, Box, Ring>;

double signed_distance(const Obstacle& o, const Vec3& p);
std::optional<double> intersect(const Obstacle& o, const Vec3& origin, const Vec3& dir, double t_min,
                                double t_max);
Aabb bounds(const Obstacle& o);
std::string type_name(const Obstacle& o);
// Throws saga::Error naming the obstacle when a parameter is non-finite or non-positive.
void validate(const Obstacle& o);

// Distance from a 2-D point to the ellipse x^2/e0^2 + y^2/e1^2 = 1 (the curve), robust to all
// positions including the axes and the centre.
double distance_to_ellipse(double e0, double e1, double x, double y);

// The ground plane z = 0 hit at t in (0, best): lowers `best` and returns true. Inline: the
// renderer calls it once per pixel.
inline bool ground_hit(const Vec3& origin, const Vec3& dir, double& best) {
  if (dir.z() >= 0.0) return false;
  const double t = -origin.z() / dir.z();
  if (t > 0.0 && t < best) {
    best = t;
    return true;
  }
  return false;
}

// First hit of a ray with an axis-aligned box: the slab test; nullopt when it misses.
std::optional<std::pair<double, double>> ray_box(const Aabb& box, const Vec3& origin, const Vec3& dir,
                                                 double t_min, double t_max);

}  // namespace saga::world
