#include "saga/world/obstacles.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"

namespace saga::world {

double Aabb::distance(const Vec3& p) const {
  const Vec3 d = (min - p).cwiseMax(p - max).cwiseMax(0.0);
  return d.norm();
}

std::optional<std::pair<double, double>> ray_box(const Aabb& box, const Vec3& o, const Vec3& d,
                                                 double t_min, double t_max) {
  double tn = t_min, tf = t_max;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d(k)) < 1e-300) {
      if (o(k) < box.min(k) || o(k) > box.max(k)) return std::nullopt;
      continue;
    }
    const double inv = 1.0 / d(k);
    double t1 = (box.min(k) - o(k)) * inv, t2 = (box.max(k) - o(k)) * inv;
    if (t1 > t2) std::swap(t1, t2);
    tn = std::max(tn, t1);
    tf = std::min(tf, t2);
    if (tn > tf) return std::nullopt;
  }
  return std::make_pair(tn, tf);
}

// ---------------------------------------------------------------------------------------------
// Cylinder

double Cylinder::signed_distance(const Vec3& p) const {
  const Vec3 axis = top - base;
  const double h = axis.norm();
  const Vec3 u = axis / h;
  const Vec3 w = p - base;
  const double y = w.dot(u);
  const double x = (w - y * u).norm();
  const double dr = x - radius;
  const double da = std::abs(y - 0.5 * h) - 0.5 * h;
  return std::hypot(std::max(dr, 0.0), std::max(da, 0.0)) + std::min(std::max(dr, da), 0.0);
}

std::optional<double> Cylinder::intersect(const Vec3& o, const Vec3& d, double t_min, double t_max) const {
  const Vec3 axis = top - base;
  const double h = axis.norm();
  const Vec3 u = axis / h;
  const Vec3 w = o - base;
  const double wa = w.dot(u), da = d.dot(u);
  const Vec3 wp = w - wa * u, dp = d - da * u;
  const double r2 = radius * radius;
  double best = t_max;
  bool hit = false;
  auto consider = [&](double t) {
    if (t > t_min && t < best) {
      best = t;
      hit = true;
    }
  };
  // Side: |wp + t dp|^2 = r^2 with the axial coordinate inside [0, h].
  const double A = dp.squaredNorm();
  if (A > 1e-300) {
    const double B = wp.dot(dp);  // half of the linear coefficient
    const double C = wp.squaredNorm() - r2;
    const double disc = B * B - A * C;
    if (disc >= 0.0) {
      const double s = std::sqrt(disc);
      // Numerically stable pair of roots.
      const double q = -(B + std::copysign(s, B));
      double t1 = q / A, t2 = (q != 0.0) ? C / q : t1;
      if (t1 > t2) std::swap(t1, t2);
      for (double t : {t1, t2}) {
        const double y = wa + t * da;
        if (y >= 0.0 && y <= h) consider(t);
      }
    }
  }
  // Caps: planes y = 0 and y = h, inside the disc.
  if (std::abs(da) > 1e-300) {
    for (double yc : {0.0, h}) {
      const double t = (yc - wa) / da;
      if ((wp + t * dp).squaredNorm() <= r2) consider(t);
    }
  }
  return hit ? std::optional<double>(best) : std::nullopt;
}

Aabb Cylinder::bounds() const {
  // Exact box of a capped cylinder: each cap disc extends r * sqrt(1 - u_k^2) along axis k.
  const Vec3 u = (top - base).normalized();
  const Vec3 e = radius * (Vec3::Ones() - u.cwiseProduct(u)).cwiseMax(0.0).cwiseSqrt();
  return {base.cwiseMin(top) - e, base.cwiseMax(top) + e};
}

// ---------------------------------------------------------------------------------------------
// Box

double Box::signed_distance(const Vec3& p) const {
  const Vec3 local = rot_z(-yaw_rad) * (p - center);
  const Vec3 q = local.cwiseAbs() - half_extent;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

std::optional<double> Box::intersect(const Vec3& o, const Vec3& d, double t_min, double t_max) const {
  const Mat3 R = rot_z(-yaw_rad);
  const Vec3 ol = R * (o - center), dl = R * d;
  const auto span = ray_box({-half_extent, half_extent}, ol, dl, -1e300, 1e300);
  if (!span) return std::nullopt;
  for (double t : {span->first, span->second}) {
    if (t > t_min && t < t_max) return t;
  }
  return std::nullopt;
}

Aabb Box::bounds() const {
  const double c = std::abs(std::cos(yaw_rad)), s = std::abs(std::sin(yaw_rad));
  const Vec3 e(c * half_extent.x() + s * half_extent.y(), s * half_extent.x() + c * half_extent.y(),
               half_extent.z());
  return {center - e, center + e};
}

// ---------------------------------------------------------------------------------------------
// Ring

namespace {

// Root of the function of Eberly's "Distance from a Point to an Ellipse" by bisection.
double ellipse_root(double r0, double z0, double z1, double g) {
  const double n0 = r0 * z0;
  double s0 = z1 - 1.0;
  double s1 = g < 0.0 ? 0.0 : std::hypot(n0, z1) - 1.0;
  double s = 0.0;
  for (int i = 0; i < 1100; ++i) {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1) break;
    const double ratio0 = n0 / (s + r0), ratio1 = z1 / (s + 1.0);
    const double gs = ratio0 * ratio0 + ratio1 * ratio1 - 1.0;
    if (gs > 0.0) {
      s0 = s;
    } else if (gs < 0.0) {
      s1 = s;
    } else {
      break;
    }
  }
  return s;
}

}  // namespace

double distance_to_ellipse(double e0, double e1, double x, double y) {
  double y0 = std::abs(x), y1 = std::abs(y);
  if (e0 < e1) {
    std::swap(e0, e1);
    std::swap(y0, y1);
  }
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0, z1 = y1 / e1;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g == 0.0) return 0.0;
      const double r0 = (e0 / e1) * (e0 / e1);
      const double s = ellipse_root(r0, z0, z1, g);
      const double x0 = r0 * y0 / (s + r0), x1 = y1 / (s + 1.0);
      return std::hypot(x0 - y0, x1 - y1);
    }
    return std::abs(y1 - e1);
  }
  const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    const double x0 = e0 * xde0, x1 = e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0));
    return std::hypot(x0 - y0, x1);
  }
  return std::abs(y0 - e0);
}

double Ring::signed_distance(const Vec3& p) const {
  const Vec3 q = p - center;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const double along = c * q.x() + s * q.y();    // in-plane horizontal coordinate
  const double normal = -s * q.x() + c * q.y();  // out of the ring's plane
  const double in_plane = distance_to_ellipse(semi_axis_h, semi_axis_v, along, q.z());
  return std::hypot(normal, in_plane) - tube_radius;
}

std::optional<double> Ring::intersect(const Vec3& o, const Vec3& d, double t_min, double t_max) const {
  const double len = d.norm();
  if (!(len > 0.0)) return std::nullopt;
  const Vec3 dn = d / len;
  const auto span = ray_box(bounds(), o, dn, t_min * len, t_max * len);
  if (!span) return std::nullopt;
  double s = span->first;
  const double s_end = span->second;
  constexpr double kEps = 1e-9;
  for (int it = 0; it < 1000 && s <= s_end; ++it) {
    const double dist = signed_distance(o + s * dn);
    if (dist < kEps) {
      const double t = s / len;
      return (t > t_min && t < t_max) ? std::optional<double>(t) : std::nullopt;
    }
    s += dist;
  }
  return std::nullopt;
}

Aabb Ring::bounds() const {
  const double c = std::abs(std::cos(yaw_rad)), s = std::abs(std::sin(yaw_rad));
  const Vec3 e(semi_axis_h * c + tube_radius, semi_axis_h * s + tube_radius, semi_axis_v + tube_radius);
  return {center - e, center + e};
}

// ---------------------------------------------------------------------------------------------

double signed_distance(const Obstacle& o, const Vec3& p) {
  return std::visit([&](const auto& x) { return x.signed_distance(p); }, o);
}

std::optional<double> intersect(const Obstacle& o, const Vec3& origin, const Vec3& dir, double t_min,
                                double t_max) {
  return std::visit([&](const auto& x) { return x.intersect(origin, dir, t_min, t_max); }, o);
}

Aabb bounds(const Obstacle& o) {
  return std::visit([](const auto& x) { return x.bounds(); }, o);
}

namespace {
struct NameOf {
  std::string operator()(const Cylinder&) const { return "cylinder"; }
  std::string operator()(const Box&) const { return "box"; }
  std::string operator()(const Ring&) const { return "ring"; }
};

void require_positive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v)) throw error(what, " must be a finite value > 0, got ", v);
}
}  // namespace

std::string type_name(const Obstacle& o) { return std::visit(NameOf{}, o); }

void validate(const Obstacle& o) {
  if (const auto* c = std::get_if<Cylinder>(&o)) {
    require_finite(c->base, "cylinder base");
    require_finite(c->top, "cylinder top");
    require_positive(c->radius, "cylinder radius");
    if (!((c->top - c->base).norm() > 0.0)) throw error("cylinder top and base must differ");
  } else if (const auto* b = std::get_if<Box>(&o)) {
    require_finite(b->center, "box center");
    require_positive(b->half_extent.minCoeff(), "box half extent");
    if (!std::isfinite(b->yaw_rad)) throw error("box yaw must be finite");
  } else if (const auto* r = std::get_if<Ring>(&o)) {
    require_finite(r->center, "ring center");
    require_positive(r->semi_axis_h, "ring semi_axis_h");
    require_positive(r->semi_axis_v, "ring semi_axis_v");
    require_positive(r->tube_radius, "ring tube_radius");
    if (!std::isfinite(r->yaw_rad)) throw error("ring yaw must be finite");
  }
}

}  // namespace saga::world
