#include "saga/plan/search/grid_astar.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <queue>
#include <unordered_map>

#include "saga/plan/search/cell_key.hpp"

namespace saga::plan {

namespace {

struct Node {
  double g = 0.0;
  std::uint64_t parent = 0;
  mapping::Cell cell;
  bool closed = false;
};

}  // namespace

std::optional<std::vector<mapping::Cell>> grid_astar(const mapping::OccupancyMap& map, const mapping::Cell& start,
                                                     const mapping::Cell& goal, const GridSearchLimits& limits) {
  if (!map.in_box(start) || !map.in_box(goal) || map.blocked(start) || map.blocked(goal)) return std::nullopt;
  const auto t0 = std::chrono::steady_clock::now();
  const auto h = [&goal](const mapping::Cell& c) { return (goal - c).cast<double>().norm(); };
  std::unordered_map<std::uint64_t, Node> nodes;
  using Entry = std::pair<double, std::uint64_t>;  // f, key
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const std::uint64_t k0 = cell_key(start), kg = cell_key(goal);
  nodes[k0] = Node{0.0, k0, start, false};
  open.emplace(h(start), k0);
  int expanded = 0;
  while (!open.empty()) {
    const auto [f, k] = open.top();
    open.pop();
    Node& n = nodes[k];
    if (n.closed) continue;
    n.closed = true;
    if (k == kg) {
      std::vector<mapping::Cell> path;
      for (std::uint64_t at = kg;; at = nodes[at].parent) {
        path.push_back(nodes[at].cell);
        if (at == k0) break;
      }
      return std::vector<mapping::Cell>(path.rbegin(), path.rend());
    }
    if (++expanded > limits.max_expansions) return std::nullopt;
    if ((expanded & 1023) == 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > limits.time_limit_s)
      return std::nullopt;
    const mapping::Cell c = n.cell;
    const double g = n.g;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const mapping::Cell m = c + mapping::Cell(dx, dy, dz);
          if (!map.in_box(m) || map.blocked(m)) continue;
          const double gm = g + std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
          const std::uint64_t km = cell_key(m);
          auto it = nodes.find(km);
          if (it != nodes.end() && (it->second.closed || it->second.g <= gm)) continue;
          nodes[km] = Node{gm, k, m, false};
          open.emplace(gm + h(m), km);
        }
  }
  return std::nullopt;
}

}  // namespace saga::plan
