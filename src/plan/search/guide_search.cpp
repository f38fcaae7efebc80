#include "saga/plan/search/guide_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "saga/core/error.hpp"

namespace saga::plan {

void GuideSearchOptions::validate() const {
  const auto positive = [](double v, const char* key, double hi) {
    if (!(v > 0 && v <= hi)) throw error("guide.", key, " must be in (0, ", hi, "] m, got ", v);
  };
  const auto cost = [](double v, const char* key) {
    if (!(v >= 0 && v <= 1e4)) throw error("guide.", key, " must be in [0, 10000], got ", v);
  };
  positive(resolution_m, "resolution_m", 2.0);
  if (!(band_below_m >= 0 && band_below_m <= 10)) throw error("guide.band_below_m must be in [0, 10] m, got ", band_below_m);
  if (!(band_above_m >= 0 && band_above_m <= 10)) throw error("guide.band_above_m must be in [0, 10] m, got ", band_above_m);
  cost(unknown_cost, "unknown_cost");
  cost(clearance_cost, "clearance_cost");
  cost(blocked_cost, "blocked_cost");
  cost(avoid_cost, "avoid_cost");
  cost(switch_cost, "switch_cost");
  if (!(hard_clearance_m >= 0 && hard_clearance_m <= 10))
    throw error("guide.hard_clearance_m must be in [0, 10] m, got ", hard_clearance_m);
  if (!(soft_clearance_m > hard_clearance_m && soft_clearance_m <= 10))
    throw error("guide.soft_clearance_m must be in (hard_clearance_m = ", hard_clearance_m, ", 10] m, got ",
                soft_clearance_m);
  if (!(avoid_radius_m >= 0 && avoid_radius_m <= 20)) throw error("guide.avoid_radius_m must be in [0, 20] m, got ", avoid_radius_m);
  if (!fence.empty()) {
    if (fence.size() != 4) throw error("guide.fence must be [x_min, y_min, x_max, y_max] (m, world) or [], got ", fence.size(), " numbers");
    for (double v : fence)
      if (!std::isfinite(v)) throw error("guide.fence: ", v, " is not a finite number");
    if (!(fence[0] < fence[2] && fence[1] < fence[3]))
      throw error("guide.fence: x_min < x_max and y_min < y_max are needed, got [", fence[0], ", ", fence[1], ", ",
                  fence[2], ", ", fence[3], "]");
  }
  if (max_expansions < 1 || max_expansions > 100000000)
    throw error("guide.max_expansions must be in [1, 1e8], got ", max_expansions);
}

Eigen::Vector2i GuideGrid::cell_of(const Vec2& p) const {
  // Clamped far outside any grid first: a cast of a huge coordinate to int is undefined.
  const Vec2 q = ((p - origin) / resolution_m).cwiseMax(Vec2::Constant(-1e9)).cwiseMin(Vec2::Constant(1e9));
  return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y()))};
}

GuideGrid project_map(const mapping::OccupancyMap& map, double height_m, const GuideSearchOptions& o) {
  if (!std::isfinite(height_m)) throw error("guide: the flight height must be finite, got ", height_m);
  const double r = map.config().resolution_m;
  // Each map column fills one grid cell: a finer grid would leave cells unfilled (unknown) in a wall.
  if (o.resolution_m < r - 1e-9)
    throw error("guide.resolution_m (", o.resolution_m, " m) must be at least map.resolution_m (", r, " m)");
  const mapping::Cell lo = map.box_min();
  const Eigen::Vector3i n = map.dims();
  GuideGrid g;
  g.resolution_m = o.resolution_m;
  g.vehicle_radius_m = map.config().inflation_m;
  g.origin = Vec2(lo.x() * r, lo.y() * r);
  g.nx = std::max(1, static_cast<int>(std::ceil(n.x() * r / o.resolution_m - 1e-9)));
  g.ny = std::max(1, static_cast<int>(std::ceil(n.y() * r / o.resolution_m - 1e-9)));
  const size_t cells = static_cast<size_t>(g.nx) * static_cast<size_t>(g.ny);
  // Per 2D cell: any occupied column, any known column.
  std::vector<unsigned char> occupied(cells, 0), known(cells, 0);
  const int z0 = std::max(lo.z(), static_cast<int>(std::floor((height_m - o.band_below_m) / r)));
  const int z1 = std::min(lo.z() + n.z() - 1, static_cast<int>(std::floor((height_m + o.band_above_m) / r)));
  std::vector<unsigned char> column_occupied, column_known;
  map.project_band(z0, z1, column_occupied, column_known);
  std::vector<int> iys(static_cast<size_t>(n.y()));
  for (int y = 0; y < n.y(); ++y) iys[static_cast<size_t>(y)] = std::min(g.ny - 1, static_cast<int>((y + 0.5) * r / o.resolution_m));
  for (int x = 0; x < n.x(); ++x) {
    const int ix = std::min(g.nx - 1, static_cast<int>((x + 0.5) * r / o.resolution_m));
    for (int y = 0; y < n.y(); ++y) {
      const size_t c = static_cast<size_t>(x) * static_cast<size_t>(n.y()) + static_cast<size_t>(y);
      const size_t k = g.at(ix, iys[static_cast<size_t>(y)]);
      occupied[k] |= column_occupied[c];
      known[k] |= column_known[c];
    }
  }
  g.kind.assign(cells, GuideGrid::Kind::kFree);
  g.clearance_m.assign(cells, static_cast<float>(o.soft_clearance_m));
  const int reach = static_cast<int>(std::ceil(o.soft_clearance_m / o.resolution_m)) + 1;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const size_t k = g.at(ix, iy);
      const Vec2 c = g.centre(ix, iy);
      const bool fenced_out =
          !o.fence.empty() && (c.x() < o.fence[0] || c.y() < o.fence[1] || c.x() > o.fence[2] || c.y() > o.fence[3]);
      if (occupied[k] || fenced_out) {
        g.kind[k] = GuideGrid::Kind::kObstacle;
      } else if (!known[k]) {
        g.kind[k] = GuideGrid::Kind::kUnknown;
      }
    }
  // The clearance: from each obstacle cell outwards (the nearest obstacle's edge, half a cell
  // nearer than its centre), capped at soft_clearance_m. An obstacle cell whose four neighbours
  // are obstacles too is nearer to nothing than they are, and is skipped.
  struct Offset {
    int dx, dy;
    float d;
  };
  std::vector<Offset> offsets;
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx) {
      const double d = std::max(0.0, o.resolution_m * (std::sqrt(double(dx * dx + dy * dy)) - 0.5));
      if (d < o.soft_clearance_m) offsets.push_back({dx, dy, static_cast<float>(d)});
    }
  const auto obstacle = [&](int ix, int iy) { return !g.inside(ix, iy) || g.kind[g.at(ix, iy)] == GuideGrid::Kind::kObstacle; };
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      if (g.kind[g.at(ix, iy)] != GuideGrid::Kind::kObstacle) continue;
      g.clearance_m[g.at(ix, iy)] = 0.0f;
      if (obstacle(ix - 1, iy) && obstacle(ix + 1, iy) && obstacle(ix, iy - 1) && obstacle(ix, iy + 1)) continue;
      for (const Offset& f : offsets) {
        const int x = ix + f.dx, y = iy + f.dy;
        if (!g.inside(x, y)) continue;
        float& c = g.clearance_m[g.at(x, y)];
        if (f.d < c) c = f.d;
      }
    }
  return g;
}

double least_clearance(const GuideGrid& g, const std::vector<Vec2>& points) {
  double least = std::numeric_limits<double>::infinity();
  for (const Vec2& p : points) {
    const Eigen::Vector2i k = g.cell_of(p);
    if (!g.inside(k.x(), k.y())) continue;
    const size_t i = g.at(k.x(), k.y());
    least = std::min(least, g.kind[i] == GuideGrid::Kind::kObstacle ? 0.0 : static_cast<double>(g.clearance_m[i]));
  }
  return least;
}

std::vector<unsigned char> corridor_cells(const GuideGrid& g, const std::vector<Vec2>& route, double radius_m) {
  std::vector<unsigned char> in(g.kind.size(), 0);
  for (size_t i = 0; i + 1 < route.size() || (i == 0 && route.size() == 1); ++i) {
    const Vec2 a = route[i], b = route.size() == 1 ? route[0] : route[i + 1];
    const Vec2 lo = a.cwiseMin(b) - Vec2::Constant(radius_m), hi = a.cwiseMax(b) + Vec2::Constant(radius_m);
    const Eigen::Vector2i c0 = g.cell_of(lo).cwiseMax(Eigen::Vector2i(0, 0));
    const Eigen::Vector2i c1 = g.cell_of(hi).cwiseMin(Eigen::Vector2i(g.nx - 1, g.ny - 1));
    const Vec2 d = b - a;
    const double len2 = d.squaredNorm();
    for (int iy = c0.y(); iy <= c1.y(); ++iy)
      for (int ix = c0.x(); ix <= c1.x(); ++ix) {
        const Vec2 p = g.centre(ix, iy);
        const double u = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
        if ((a + u * d - p).norm() <= radius_m) in[g.at(ix, iy)] = 1;
      }
  }
  return in;
}

namespace {

// The cost per metre of entering a cell.
double cell_multiplier(const GuideGrid& g, size_t k, const GuideSearchOptions& o, double radius_m, bool avoided,
                       bool switched) {
  double m = 1.0;
  if (g.kind[k] == GuideGrid::Kind::kUnknown) m += o.unknown_cost;
  const double d = g.clearance_m[k];
  if (d < o.soft_clearance_m)
    m += o.clearance_cost * std::min(1.0, (o.soft_clearance_m - d) / (o.soft_clearance_m - o.hard_clearance_m));
  if (d < radius_m) m += o.blocked_cost;
  if (avoided) m += o.avoid_cost;
  if (switched) m += o.switch_cost;
  return m;
}

}  // namespace

std::optional<GuideRoute> guide_search(const GuideGrid& g, const Vec2& start, const Vec2& goal,
                                       const GuideSearchOptions& o, const std::vector<Vec2>& avoid,
                                       const std::vector<Vec2>& prefer) {
  if (!start.allFinite() || !goal.allFinite()) throw error("guide search: the start and the goal must be finite");
  const Eigen::Vector2i s = g.cell_of(start);
  if (!g.inside(s.x(), s.y())) return std::nullopt;
  const size_t cells = g.kind.size();
  const size_t virtual_goal = cells;  // the goal beyond the grid
  Eigen::Vector2i t = g.cell_of(goal);
  const bool beyond = !g.inside(t.x(), t.y());
  bool redirected = false;
  if (!beyond && g.kind[g.at(t.x(), t.y())] == GuideGrid::Kind::kObstacle) {
    redirected = true;
    // The goal's nearest cell that is no obstacle.
    double best = std::numeric_limits<double>::infinity();
    for (int iy = 0; iy < g.ny; ++iy)
      for (int ix = 0; ix < g.nx; ++ix)
        if (g.kind[g.at(ix, iy)] != GuideGrid::Kind::kObstacle) {
          const double d = (g.centre(ix, iy) - goal).squaredNorm();
          if (d < best) best = d, t = Eigen::Vector2i(ix, iy);
        }
    if (!std::isfinite(best)) return std::nullopt;
  }
  const size_t target = beyond ? virtual_goal : g.at(t.x(), t.y());
  std::vector<unsigned char> avoided(cells, 0);
  if (o.avoid_cost > 0 && o.avoid_radius_m > 0)
    for (const Vec2& a : avoid) {
      const int reach = static_cast<int>(std::ceil(o.avoid_radius_m / g.resolution_m));
      const Eigen::Vector2i c = g.cell_of(a);
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx)
          if (g.inside(c.x() + dx, c.y() + dy) && (g.centre(c.x() + dx, c.y() + dy) - a).norm() <= o.avoid_radius_m)
            avoided[g.at(c.x() + dx, c.y() + dy)] = 1;
    }

  const bool preferring = !prefer.empty() && o.switch_cost > 0;
  const std::vector<unsigned char> preferred =
      preferring ? corridor_cells(g, prefer, 1.5 * g.resolution_m) : std::vector<unsigned char>();

  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(cells + 1, inf);
  std::vector<int> parent(cells + 1, -1);
  std::vector<unsigned char> closed(cells + 1, 0);
  const auto h = [&](size_t k) {
    if (k == virtual_goal) return 0.0;
    const int ix = static_cast<int>(k % static_cast<size_t>(g.nx)), iy = static_cast<int>(k / static_cast<size_t>(g.nx));
    return beyond ? (g.centre(ix, iy) - goal).norm() : (g.centre(ix, iy) - g.centre(t.x(), t.y())).norm();
  };
  using Entry = std::pair<double, size_t>;  // f, cell
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const size_t k0 = g.at(s.x(), s.y());
  cost[k0] = 0.0;
  open.emplace(h(k0), k0);
  const double radius = g.vehicle_radius_m;
  int expanded = 0;
  while (!open.empty()) {
    const size_t k = open.top().second;  // a plain variable: a lambda below captures it
    open.pop();
    if (closed[k]) continue;
    closed[k] = 1;
    if (k == target) break;
    if (++expanded > o.max_expansions) return std::nullopt;
    const int ix = static_cast<int>(k % static_cast<size_t>(g.nx)), iy = static_cast<int>(k / static_cast<size_t>(g.nx));
    const auto relax = [&](size_t m, double c) {
      if (!closed[m] && c < cost[m]) {
        cost[m] = c;
        parent[m] = static_cast<int>(k);
        open.emplace(c + h(m), m);
      }
    };
    // Off the grid through an edge the goal lies beyond (across that edge's line), so that the
    // straight run from there never crosses the grid again.
    if (beyond && ((ix == 0 && goal.x() < g.origin.x()) || (iy == 0 && goal.y() < g.origin.y()) ||
                   (ix == g.nx - 1 && goal.x() > g.origin.x() + g.nx * g.resolution_m) ||
                   (iy == g.ny - 1 && goal.y() > g.origin.y() + g.ny * g.resolution_m)))
      relax(virtual_goal, cost[k] + (g.centre(ix, iy) - goal).norm());
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !g.inside(ix + dx, iy + dy)) continue;
        const size_t m = g.at(ix + dx, iy + dy);
        if (g.kind[m] == GuideGrid::Kind::kObstacle) continue;
        // No corner cutting between two obstacle cells.
        if (dx != 0 && dy != 0 &&
            (g.kind[g.at(ix + dx, iy)] == GuideGrid::Kind::kObstacle || g.kind[g.at(ix, iy + dy)] == GuideGrid::Kind::kObstacle))
          continue;
        const double length = g.resolution_m * ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
        relax(m, cost[k] + length * cell_multiplier(g, m, o, radius, avoided[m] != 0, preferring && !preferred[m]));
      }
  }
  if (!closed[target]) return std::nullopt;

  GuideRoute route;
  route.cost = cost[target];
  route.through_edge = beyond;
  std::vector<Vec2> reversed;
  reversed.push_back(redirected ? g.centre(t.x(), t.y()) : goal);  // a goal on an obstacle: its nearest free cell
  for (int k = parent[target]; k >= 0; k = parent[static_cast<size_t>(k)]) {
    const size_t u = static_cast<size_t>(k);
    reversed.push_back(g.centre(static_cast<int>(u % static_cast<size_t>(g.nx)), static_cast<int>(u / static_cast<size_t>(g.nx))));
  }
  if (!beyond && target == k0 && !redirected) reversed.push_back(g.centre(s.x(), s.y()));
  route.points.assign(reversed.rbegin(), reversed.rend());
  for (size_t i = 1; i < route.points.size(); ++i) route.length_m += (route.points[i] - route.points[i - 1]).norm();
  return route;
}

}  // namespace saga::plan
