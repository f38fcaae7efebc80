#pragma once
// The guide's search: a route to the goal over what the vehicle has seen, for a local planner
// whose one horizon cannot see around a wall of obstacles. The occupancy map
// (saga/mapping/occupancy_map.hpp) is projected onto a 2D grid over a height band around the
// flight height; 8-connected A* finds the cheapest route through it to the goal, or, when the
// goal lies beyond the map's box, to an edge the goal lies beyond and on in a straight line that
// never crosses the grid again (the edge cell's cost-to-go is its distance to the goal, so the
// straight-line heuristic stays consistent).
//
// A cell of the grid is
//  - an obstacle when any map cell of its column in the band is occupied (before the map's own
//    inflation): never entered;
//  - unknown when every map cell of its column in the band is unknown: entered at (1 +
//    unknown_cost) times its length (0: unknown space is free, as in Ego-planner);
//  - otherwise free.
// Nearness costs too: at distance d from the nearest obstacle cell a step's length is multiplied
// by (1 + clearance_cost * ramp), ramp = 1 below hard_clearance_m, falling linearly to 0 at
// soft_clearance_m; cells nearer than the vehicle's radius (the map's inflation) than an obstacle
// cost another blocked_cost. Every cost is finite but the obstacle's, so a vehicle that finds
// itself near an obstacle still gets a route out. Places given as `avoid` (the dead ends a stall
// was detected in) add avoid_cost within avoid_radius_m. A route given as `prefer` (the one flown
// so far) makes every cell whose centre lies farther than 1.5 cells from it cost switch_cost more,
// so that a new route replaces it only when it is cheaper by that much: without this, two ways
// round a pillar of nearly equal cost take turns frame after frame and the vehicle, steered left
// and right, stops between them.
#include <optional>
#include <vector>


#include "saga/core/types.hpp"
#include "saga/mapping/occupancy_map.hpp"

namespace saga::plan {

using Vec2 = Eigen::Vector2d;  // world x, y

struct GuideSearchOptions {
  double resolution_m = 0.2;       // the 2D grid's cell, at least the map's (a multiple is not needed)
  double band_below_m = 0.6;       // the band: from this below the flight height...
  double band_above_m = 0.6;       // ...to this above it
  double unknown_cost = 0.5;       // an unknown cell's extra cost per metre
  double hard_clearance_m = 0.5;   // nearer than this to an obstacle: the full clearance cost
  double soft_clearance_m = 1.0;   // from here out, none
  double clearance_cost = 4.0;     // the full clearance cost per metre
  double blocked_cost = 20.0;      // nearer than the vehicle's radius: this much more per metre
  double avoid_radius_m = 1.5;     // an avoided place's reach
  double avoid_cost = 10.0;        // and its cost per metre
  double switch_cost = 0.5;        // off the preferred route: this much more per metre
  // The area the vehicle may fly in (a geofence), world [x_min, y_min, x_max, y_max]: cells
  // outside it are obstacles. Empty: no fence.
  std::vector<double> fence;
  int max_expansions = 200000;     // cells expanded before giving up

  void validate() const;  // throws saga::Error naming the bad field (as guide.KEY)
};

// The projected grid: one entry per 2D cell of the map's box, row-major in x then y.
struct GuideGrid {
  enum class Kind : unsigned char { kFree, kUnknown, kObstacle };
  double resolution_m = 0.2;
  double vehicle_radius_m = 0.25;  // the map's inflation: nearer than this costs blocked_cost
  Vec2 origin = Vec2::Zero();  // the world x, y of cell (0, 0)'s lower corner
  int nx = 0, ny = 0;
  std::vector<Kind> kind;
  std::vector<float> clearance_m;  // to the nearest obstacle cell's centre, capped at soft_clearance_m

  bool inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx && iy < ny; }
  size_t at(int ix, int iy) const { return static_cast<size_t>(iy) * static_cast<size_t>(nx) + static_cast<size_t>(ix); }
  Vec2 centre(int ix, int iy) const { return origin + resolution_m * Vec2(ix + 0.5, iy + 0.5); }
  // The cell holding `p` (world x, y); may lie outside the grid.
  Eigen::Vector2i cell_of(const Vec2& p) const;
};

// The map's box projected over [height - band_below_m, height + band_above_m]; cells whose centres
// lie outside the fence are obstacles.
GuideGrid project_map(const mapping::OccupancyMap& map, double height_m, const GuideSearchOptions& options);

// The least clearance_m of the cells that `points` (world x, y) fall in, 0 where one is an
// obstacle cell; points off the grid are skipped (infinity when none is on it). Within a cell's half-diagonal and the projection's rounding (about
// 0.2 m at 0.2 m cells) of the points' true distance from the obstacle cells, below the cap.
double least_clearance(const GuideGrid& grid, const std::vector<Vec2>& points);

struct GuideRoute {
  std::vector<Vec2> points;  // world x, y from the start cell's centre to the goal (the goal last)
  double length_m = 0.0;     // the polyline's length (the straight run beyond the box included)
  double cost = 0.0;         // the search's cost (>= length_m)
  bool through_edge = false;  // the goal lies beyond the grid: the route leaves it and runs on straight
};

// The cheapest route from `start` to `goal` (world x, y) on `grid`; nullopt when the start lies
// outside the grid, when no route exists (the start walled in), or when max_expansions is
// reached first. The start's own cell is left whatever it holds. A goal on an obstacle cell inside the grid is reached at its
// nearest free cell (the route ends there).
std::optional<GuideRoute> guide_search(const GuideGrid& grid, const Vec2& start, const Vec2& goal,
                                       const GuideSearchOptions& options, const std::vector<Vec2>& avoid = {},
                                       const std::vector<Vec2>& prefer = {});

// The cells of `grid` whose centres lie within `radius_m` of the polyline `route` (1 = within).
std::vector<unsigned char> corridor_cells(const GuideGrid& grid, const std::vector<Vec2>& route, double radius_m);

}  // namespace saga::plan
