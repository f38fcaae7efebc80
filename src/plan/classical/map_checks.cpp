#include "saga/plan/classical/map_checks.hpp"

#include <algorithm>
#include <cmath>

namespace saga::plan {

std::optional<double> first_blocked(const mapping::OccupancyMap& map, const UniformBspline& b, double from, double to,
                                    int min_samples, const Vec3& exempt_centre, double exempt_radius_m) {
  const double step = map.config().resolution_m / 2;
  const double speed = std::max(b.max_axis_velocity() * std::sqrt(3.0), 1e-3);
  const int samples = std::max(min_samples, static_cast<int>(std::ceil((to - from) * speed / step)));
  for (int k = 0; k <= samples; ++k) {
    const double t = from + (to - from) * k / samples;
    const Vec3 p = b.position(t);
    if (map.blocked(p) && !(exempt_radius_m > 0 && (p - exempt_centre).norm() < exempt_radius_m)) return t;
  }
  return std::nullopt;
}

}  // namespace saga::plan
