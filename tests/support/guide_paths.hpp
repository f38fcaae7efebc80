#pragma once
// Brute-force measures of a route on a guide's grid, shared by the guide's tests.
#include <algorithm>
#include <limits>
#include <vector>

#include "saga/plan/search/guide_search.hpp"

namespace saga::testing {

using plan::Vec2;

// Within 1.5 cells of the polyline, by every segment's distance.
inline bool near_route(const plan::GuideGrid& g, const Vec2& p, const std::vector<Vec2>& route) {
  for (size_t i = 0; i + 1 < route.size(); ++i) {
    const Vec2 a = route[i], d = route[i + 1] - a;
    const double u = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    if ((a + u * d - p).norm() <= 1.5 * g.resolution_m) return true;
  }
  return false;
}

// The smallest clearance a world-frame path keeps from the obstacle cells of `g` (brute force
// over every obstacle cell, to its square's nearest point), and whether it enters one.
inline double path_clearance(const plan::GuideGrid& g, const std::vector<Vec2>& path) {
  double least = std::numeric_limits<double>::infinity();
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      if (g.kind[g.at(ix, iy)] != plan::GuideGrid::Kind::kObstacle) continue;
      const Vec2 lo = g.origin + g.resolution_m * Vec2(ix, iy), hi = lo + Vec2::Constant(g.resolution_m);
      for (const Vec2& p : path) least = std::min(least, (p - p.cwiseMax(lo).cwiseMin(hi)).norm());
    }
  return least;
}

inline std::vector<Vec2> segment(const Vec2& a, const Vec2& b, int samples = 200) {
  std::vector<Vec2> s;
  for (int i = 0; i <= samples; ++i) s.push_back(a + (b - a) * (static_cast<double>(i) / samples));
  return s;
}

}  // namespace saga::testing
