#include "saga/plan/guide/guided_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/stopwatch.hpp"
#include "saga/plan/manoeuvres.hpp"

namespace saga::plan {

void GuideOptions::validate() const {
  search.validate();
  if (fuse_every_frames < 1 || fuse_every_frames > 1000)
    throw error("guide.fuse_every_frames must be in [1, 1000], got ", fuse_every_frames);
  if (pixel_stride < 0 || pixel_stride > 64) throw error("guide.pixel_stride must be in [0, 64], got ", pixel_stride);
  if (!(lookahead_m >= 0.5 && lookahead_m <= 50)) throw error("guide.lookahead_m must be in [0.5, 50] m, got ", lookahead_m);
  if (!(goal_distance_m >= 0 && goal_distance_m <= 1000))
    throw error("guide.goal_distance_m must be in [0, 1000] m, got ", goal_distance_m);
  if (!(search_interval_s >= 0 && search_interval_s <= 10))
    throw error("guide.search_interval_s must be in [0, 10] s, got ", search_interval_s);
  if (search_every_frames < 1 || search_every_frames > 1000)
    throw error("guide.search_every_frames must be in [1, 1000], got ", search_every_frames);
  if (!(stall_s > 0 && stall_s <= 600)) throw error("guide.stall_s must be in (0, 600] s, got ", stall_s);
  if (!(stall_progress_m > 0 && stall_progress_m <= 100))
    throw error("guide.stall_progress_m must be in (0, 100] m, got ", stall_progress_m);
  if (!(reroute_m > 0 && reroute_m <= 1000)) throw error("guide.reroute_m must be in (0, 1000] m, got ", reroute_m);
  if (!(escape_speed_mps > 0 && escape_speed_mps <= 20))
    throw error("guide.escape_speed_mps must be in (0, 20] m/s, got ", escape_speed_mps);
  if (!(escape_heading_deg > 0 && escape_heading_deg <= 180))
    throw error("guide.escape_heading_deg must be in (0, 180] deg, got ", escape_heading_deg);
  if (!(escape_max_s > 0 && escape_max_s <= 60)) throw error("guide.escape_max_s must be in (0, 60] s, got ", escape_max_s);
}

GuideOptions read_guide_options(const Config& config) {
  GuideOptions o;
  GuideSearchOptions& s = o.search;
  SectionReader(config.section("guide"), config.source() + ": guide")
      .field("resolution_m", s.resolution_m)
      .field("band_below_m", s.band_below_m)
      .field("band_above_m", s.band_above_m)
      .field("unknown_cost", s.unknown_cost)
      .field("hard_clearance_m", s.hard_clearance_m)
      .field("soft_clearance_m", s.soft_clearance_m)
      .field("clearance_cost", s.clearance_cost)
      .field("blocked_cost", s.blocked_cost)
      .field("avoid_radius_m", s.avoid_radius_m)
      .field("avoid_cost", s.avoid_cost)
      .field("switch_cost", s.switch_cost)
      .field("fence", s.fence)
      .field("max_expansions", s.max_expansions)
      .field("pixel_stride", o.pixel_stride)
      .field("fuse_every_frames", o.fuse_every_frames)
      .field("lookahead_m", o.lookahead_m)
      .field("goal_distance_m", o.goal_distance_m)
      .field("search_interval_s", o.search_interval_s)
      .field("search_every_frames", o.search_every_frames)
      .field("steer_yaw", o.steer_yaw)
      .field("escape", o.escape)
      .field("stall_s", o.stall_s)
      .field("stall_progress_m", o.stall_progress_m)
      .field("reroute_m", o.reroute_m)
      .field("escape_speed_mps", o.escape_speed_mps)
      .field("escape_heading_deg", o.escape_heading_deg)
      .field("escape_max_s", o.escape_max_s)
      .finish();
  o.validate();
  return o;
}

GuidedPlanner::GuidedPlanner(std::unique_ptr<Planner> base, const GuideOptions& options,
                             const mapping::OccupancyConfig& map, const world::CameraConfig& camera,
                             const MotionLimits& flight_limits)
    : base_(std::move(base)), options_(options), map_config_(map), camera_(camera), limits_(flight_limits) {
  if (!base_) throw error("the guide needs a base planner");
  options_.validate();
  if (options_.pixel_stride > 0) map_config_.pixel_stride = options_.pixel_stride;
  map_config_.validate();
  map_ = mapping::OccupancyMap(map_config_);
  camera_.validate();
  limits_.validate();
}

std::string GuidedPlanner::name() const {
  std::string n = base_->name();
  const std::string check = "+check";
  if (n.size() > check.size() && n.compare(n.size() - check.size(), check.size(), check) == 0)
    return n.substr(0, n.size() - check.size()) + "+guide" + check;
  return n + "+guide";
}

void GuidedPlanner::reset() {
  base_->reset();
  map_ = mapping::OccupancyMap(map_config_);
  route_.clear();
  route_length_m_ = 0.0;
  avoid_.clear();
  frames_since_search_ = 0;
  frames_ = 0;
  last_search_s_ = -1e300;
  tracking_ = false;
  positions_.clear();
  escape_since_.reset();
}

void GuidedPlanner::search(const Vec3& position, const Vec3& goal, bool keep_to_route) {
  const GuideGrid grid = project_map(map_, position.z(), options_.search);
  const std::optional<GuideRoute> r = guide_search(grid, position.head<2>(), goal.head<2>(), options_.search, avoid_,
                                                   keep_to_route ? route_ : std::vector<Vec2>());
  route_.clear();
  route_length_m_ = 0.0;
  if (!r) return;
  route_ = r->points;
  route_length_m_ = r->length_m;
}

std::optional<GuidedPlanner::Carrot> GuidedPlanner::carrot(const Vec3& position, const Vec3& goal) const {
  if (route_.size() < 2) return std::nullopt;
  const Vec2 p = position.head<2>();
  // The nearest point of the route to the vehicle.
  size_t seg = 0;
  double along = 0.0, best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < route_.size(); ++i) {
    const Vec2 a = route_[i], d = route_[i + 1] - route_[i];
    const double len2 = d.squaredNorm();
    const double u = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double dist = (a + u * d - p).squaredNorm();
    if (dist < best) best = dist, seg = i, along = u;
  }
  // lookahead_m on from there.
  double left = options_.lookahead_m;
  Vec2 at = route_[seg] + along * (route_[seg + 1] - route_[seg]);
  double remaining = 0.0;  // the route's length from the nearest point to the goal
  for (size_t i = seg; i + 1 < route_.size(); ++i)
    remaining += (i == seg ? (1.0 - along) : 1.0) * (route_[i + 1] - route_[i]).norm();
  Vec2 c = route_.back();
  for (size_t i = seg; i + 1 < route_.size(); ++i) {
    const Vec2 b = route_[i + 1];
    const double l = (b - at).norm();
    if (l >= left) {
      c = at + (b - at) * (left / l);
      left = 0.0;
      break;
    }
    left -= l;
    at = b;
  }
  if (left > 0.0) return Carrot{goal, remaining};  // the goal is nearer than the look-ahead along the route
  const double share = remaining > 0 ? std::min(1.0, options_.lookahead_m / remaining) : 1.0;
  return Carrot{Vec3(c.x(), c.y(), position.z() + share * (goal.z() - position.z())), remaining};
}

bool GuidedPlanner::stalled(double t, const Vec3& position) {
  if (!tracking_) {
    tracking_ = true;
    best_length_m_ = route_length_m_;
    best_since_s_ = t;
    positions_.clear();
  }
  positions_.emplace_back(t, position);
  while (positions_.size() > 1 && positions_[1].first <= t - options_.stall_s) positions_.erase(positions_.begin());
  if (!route_.empty()) {
    if (route_length_m_ < best_length_m_ - options_.stall_progress_m || route_length_m_ > best_length_m_ + options_.reroute_m) {
      best_length_m_ = route_length_m_;  // progress, or a much longer way found: the clock restarts
      best_since_s_ = t;
    } else if (route_length_m_ > best_length_m_) {
      best_length_m_ = route_length_m_;  // the way grew as the camera saw more: progress counts from here
    }
  }
  const bool no_progress = t - best_since_s_ >= options_.stall_s;
  // Moved less than stall_progress_m since stall_s ago (the oldest kept position is that old).
  const bool no_motion = t - positions_.front().first >= options_.stall_s &&
                         (position - positions_.front().second).head<2>().norm() < options_.stall_progress_m;
  return no_progress || no_motion;
}

PlanResult GuidedPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(r, camera_.intrinsics.width, camera_.intrinsics.height);
  const auto tm = std::chrono::steady_clock::now();
  if (frames_++ % options_.fuse_every_frames == 0) {
    map_.move_to(r.position_world);
    map_.fuse(*r.depth, camera_, pose_of(r.position_world, r.R_wb));
  }
  const double map_ms = ms_since(tm);

  const Vec3 p = r.position_world;
  const Vec3 goal = p + r.R_wb * r.goal_body;
  const bool timed = std::isfinite(r.time_s);
  double search_ms = 0.0;
  bool stall = false;
  ++frames_since_search_;
  const bool due = timed ? r.time_s - last_search_s_ >= options_.search_interval_s - 1e-9
                         : frames_since_search_ >= options_.search_every_frames || route_.empty();
  if (due) {
    const auto ts = std::chrono::steady_clock::now();
    search(p, goal, /*keep_to_route=*/true);
    frames_since_search_ = 0;
    if (timed) last_search_s_ = r.time_s;
    if (timed && options_.escape && !escape_since_ && stalled(r.time_s, p)) {
      stall = true;
      avoid_.push_back(p.head<2>());
      search(p, goal, /*keep_to_route=*/false);  // around the place just avoided, any way
      escape_since_ = r.time_s;
      tracking_ = false;  // the progress clock restarts after the escape
    }
    search_ms = ms_since(ts);
  }

  const std::optional<Carrot> c = carrot(p, goal);
  Vec3 carrot_body = r.goal_body;
  bool steer = false;
  if (c) {
    // The carrot's bearing at the networks' goal distance (unless the route ends nearer), its
    // height on the straight climb to the goal's over the route's remaining length.
    const Vec2 to = c->point.head<2>() - p.head<2>();
    const double d = to.norm();
    if (d > 1e-3) {
      const double reach = std::max(d, std::min(options_.goal_distance_m, c->remaining_m));
      const double climb = c->remaining_m > 0 ? std::min(1.0, reach / c->remaining_m) * (goal.z() - p.z()) : 0.0;
      const Vec2 ahead = to * (reach / d);
      carrot_body = r.R_wb.transpose() * Vec3(ahead.x(), ahead.y(), climb);
      steer = true;
    }
  }

  if (escape_since_) {
    // A new route the camera faces needs no manoeuvre; else brake, turning, until slow and facing it.
    const double bearing = std::atan2(carrot_body.y(), carrot_body.x());
    const bool slow = r.velocity_body.norm() < options_.escape_speed_mps;
    const bool facing = std::abs(bearing) <= options_.escape_heading_deg * kPi / 180.0;
    if ((facing && (slow || stall)) || !timed || r.time_s - *escape_since_ >= options_.escape_max_s) {
      escape_since_.reset();
    } else {
      State start;
      start.velocity = r.velocity_body;
      start.acceleration = r.accel_body;
      PlanResult result;
      result.candidates.push_back(manoeuvre(PlanSource::kEscape, brake_trajectory(start, limits_.max_accel_mps2)));
      result.chosen = 0;
      result.look_yaw_rad = bearing;
      if (steer && options_.steer_yaw) result.steer_goal_body = carrot_body;
      result.stall = stall;
      result.parts.map_ms = map_ms;
      result.parts.search_ms = search_ms;
      result.latency_ms = ms_since(t0);
      return result;
    }
  }

  PlanRequest guided = r;
  if (steer) guided.goal_body = carrot_body;
  PlanResult result = base_->plan(guided);
  if (steer && options_.steer_yaw) result.steer_goal_body = carrot_body;
  result.stall = result.stall || stall;
  result.parts.map_ms += map_ms;
  result.parts.search_ms += search_ms;
  result.latency_ms = ms_since(t0);
  return result;
}

}  // namespace saga::plan
