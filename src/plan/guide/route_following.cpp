// Where on its route the guide steers (saga/plan/guide/guided_planner.hpp): the nearest place on
// the route, a point some metres along it, the carrot the base planner is given, the escape's
// trajectory along the route, and whether a straight line keeps clear of the grid's obstacles.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "saga/plan/guide/guided_planner.hpp"

namespace saga::plan {

GuidedPlanner::RoutePlace GuidedPlanner::nearest_on_route(const Vec2& p) const {
  RoutePlace place;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < route_.size(); ++i) {
    const Vec2 a = route_[i], d = route_[i + 1] - route_[i];
    const double len2 = d.squaredNorm();
    const double u = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double dist = (a + u * d - p).squaredNorm();
    if (dist < best) best = dist, place = {i, u};
  }
  return place;
}

std::optional<GuidedPlanner::RoutePoint> GuidedPlanner::point_ahead(const RoutePlace& place, double ahead) const {
  const size_t seg = place.segment;
  double left = ahead;
  Vec2 at = route_[seg] + place.along * (route_[seg + 1] - route_[seg]);
  for (size_t i = seg; i + 1 < route_.size(); ++i) {
    const Vec2 b = route_[i + 1];
    const double l = (b - at).norm();
    if (l >= left && l > 0) return RoutePoint{at + (b - at) * (left / l), (b - at) / l};
    left -= l;
    at = b;
  }
  return std::nullopt;
}

std::optional<GuidedPlanner::Carrot> GuidedPlanner::carrot(const Vec3& position, const Vec3& goal) const {
  if (route_.size() < 2) return std::nullopt;
  const Vec2 p = position.head<2>();
  const RoutePlace place = nearest_on_route(p);
  // The route's length from the nearest point to the goal.
  double remaining = 0.0;
  for (size_t i = place.segment; i + 1 < route_.size(); ++i)
    remaining += (i == place.segment ? (1.0 - place.along) : 1.0) * (route_[i + 1] - route_[i]).norm();
  const std::optional<RoutePoint> far = point_ahead(place, options_.lookahead_m);
  if (!far) return Carrot{goal, remaining};  // the goal is nearer than the look-ahead along the route
  Vec2 c = far->point;
  if (options_.sight_clearance_m > 0 && grid_.nx > 0) {
    // The vehicle's own clearance, when less, is the bar: a vehicle near a pillar still gets a carrot.
    const Eigen::Vector2i at = grid_.cell_of(p);
    const double own = grid_.inside(at.x(), at.y()) ? grid_.clearance_m[grid_.at(at.x(), at.y())] : options_.sight_clearance_m;
    const double bar = std::min(options_.sight_clearance_m, own);
    c = far->point;  // when no point down to sight_min_m is in sight: the far one, as without the option
    for (double ahead = options_.lookahead_m; ahead >= options_.sight_min_m - 1e-9; ahead -= grid_.resolution_m) {
      const Vec2 q = point_ahead(place, ahead).value_or(*far).point;
      if (in_sight(p, q, bar)) {
        c = q;
        break;
      }
    }
  }
  const double share = remaining > 0 ? std::min(1.0, options_.lookahead_m / remaining) : 1.0;
  return Carrot{Vec3(c.x(), c.y(), position.z() + share * (goal.z() - position.z())), remaining};
}

std::optional<Quintic> GuidedPlanner::follow_route(const PlanRequest& r) const {
  if (route_.size() < 2 || grid_.nx == 0) return std::nullopt;
  const Vec3 p = r.position_world;
  const RoutePlace place = nearest_on_route(p.head<2>());
  const Eigen::Vector2i at = grid_.cell_of(p.head<2>());
  const double own = grid_.inside(at.x(), at.y()) ? grid_.clearance_m[grid_.at(at.x(), at.y())] : 0.0;
  const double bar = std::min(options_.escape_clearance_m, own);
  State start;
  start.velocity = r.velocity_body;
  start.acceleration = r.accel_body;
  const double v_end = std::min(options_.escape_follow_speed_mps, limits_.max_speed_mps);
  for (const double step : {2.0, 1.0}) {
    const std::optional<RoutePoint> q = point_ahead(place, step);
    if (!q) continue;
    State end;
    end.position = r.R_wb.transpose() * Vec3(q->point.x() - p.x(), q->point.y() - p.y(), 0.0);
    end.velocity = r.R_wb.transpose() * Vec3(q->tangent.x() * v_end, q->tangent.y() * v_end, 0.0);
    const double duration = std::clamp(2.0 * end.position.norm() / (start.velocity.norm() + v_end), 0.5, 10.0);
    const Quintic path(start, end, duration);
    std::vector<Vec2> samples;
    bool feasible = true;
    for (double t = 0.0; feasible && t <= duration + 1e-9; t += 0.05) {
      samples.push_back((p + r.R_wb * path.position(t)).head<2>());
      feasible = path.velocity(t).norm() <= std::max(limits_.max_speed_mps, start.velocity.norm()) + 1e-6 &&
                 path.acceleration(t).norm() <= std::max(limits_.max_accel_mps2, start.acceleration.norm()) + 1e-6;
    }
    // Every sample on the grid, never on an obstacle cell (even from a vehicle already inside
    // one's reach), and on a cell the map knows free beyond the first metre (beside the vehicle
    // the camera's field of view leaves cells unseen), clear by the bar.
    const bool seen_free = std::all_of(samples.begin(), samples.end(), [&](const Vec2& w) {
      const Eigen::Vector2i k = grid_.cell_of(w);
      if (!grid_.inside(k.x(), k.y())) return false;
      const GuideGrid::Kind kind = grid_.kind[grid_.at(k.x(), k.y())];
      return kind == GuideGrid::Kind::kFree || (kind == GuideGrid::Kind::kUnknown && (w - p.head<2>()).norm() <= 1.0);
    });
    const bool clear = feasible && seen_free && least_clearance(grid_, samples) >= bar - 1e-6;
    if (clear) return path;
  }
  return std::nullopt;
}

bool GuidedPlanner::in_sight(const Vec2& a, const Vec2& b, double clearance) const {
  const int samples = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * grid_.resolution_m))));
  std::vector<Vec2> line;
  for (int i = 1; i <= samples; ++i) line.push_back(a + (b - a) * (static_cast<double>(i) / samples));
  return least_clearance(grid_, line) >= clearance - 1e-6;
}

}  // namespace saga::plan
