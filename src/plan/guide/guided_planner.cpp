#include "saga/plan/guide/guided_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>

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
  if (!(fence_inset_m <= 1000) || std::isnan(fence_inset_m))
    throw error("guide.fence_inset_m must be at most 1000 m (< 0: no fence from the flight region), got ", fence_inset_m);
  if (!(map_height_m == 0 || (map_height_m >= search.band_below_m + search.band_above_m && map_height_m <= 100)))
    throw error("guide.map_height_m must be 0 (map.size_m's) or in [guide.band_below_m + guide.band_above_m = ",
                search.band_below_m + search.band_above_m, ", 100] m, got ", map_height_m);
  if (!(lookahead_m >= 0.5 && lookahead_m <= 50)) throw error("guide.lookahead_m must be in [0.5, 50] m, got ", lookahead_m);
  if (!(sight_clearance_m >= 0 && sight_clearance_m <= search.soft_clearance_m))
    throw error("guide.sight_clearance_m must be in [0, guide.soft_clearance_m = ", search.soft_clearance_m,
                "] m (the grid's clearance is known up to that), got ", sight_clearance_m);
  if (!(sight_min_m > 0 && sight_min_m <= lookahead_m))
    throw error("guide.sight_min_m must be in (0, guide.lookahead_m = ", lookahead_m, "] m, got ", sight_min_m);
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
  if (!(escape_follow_m >= 0 && escape_follow_m <= 100))
    throw error("guide.escape_follow_m must be in [0, 100] m, got ", escape_follow_m);
  if (!(escape_follow_speed_mps > 0 && escape_follow_speed_mps <= 20))
    throw error("guide.escape_follow_speed_mps must be in (0, 20] m/s, got ", escape_follow_speed_mps);
  if (!(escape_follow_max_s > 0 && escape_follow_max_s <= 600))
    throw error("guide.escape_follow_max_s must be in (0, 600] s, got ", escape_follow_max_s);
  if (!(escape_clearance_m >= 0 && escape_clearance_m <= search.soft_clearance_m))
    throw error("guide.escape_clearance_m must be in [0, guide.soft_clearance_m = ", search.soft_clearance_m,
                "] m, got ", escape_clearance_m);
}

void GuideOptions::fence_to_region(const world::Aabb& region) {
  if (!search.fence.empty() || fence_inset_m < 0) return;
  const double d = fence_inset_m;
  if (!(region.max.x() - region.min.x() > 2 * d && region.max.y() - region.min.y() > 2 * d))
    throw error("guide.fence_inset_m (", d, " m) leaves nothing of the flight region [", region.min.x(), ", ",
                region.min.y(), "] - [", region.max.x(), ", ", region.max.y(), "]");
  search.fence = {region.min.x() + d, region.min.y() + d, region.max.x() - d, region.max.y() - d};
  search.validate();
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
      .field("map_height_m", o.map_height_m)
      .field("fence_inset_m", o.fence_inset_m)
      .field("fuse_every_frames", o.fuse_every_frames)
      .field("fuse_beside", o.fuse_beside)
      .field("lookahead_m", o.lookahead_m)
      .field("sight_clearance_m", o.sight_clearance_m)
      .field("sight_min_m", o.sight_min_m)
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
      .field("escape_follow_m", o.escape_follow_m)
      .field("escape_follow_speed_mps", o.escape_follow_speed_mps)
      .field("escape_follow_max_s", o.escape_follow_max_s)
      .field("escape_clearance_m", o.escape_clearance_m)
      .finish();
  o.validate();
  return o;
}

// One job at a time on a thread of its own: run() hands it over, wait() returns when it is done
// (rethrowing what it threw).
class GuidedPlanner::FuseWorker {
 public:
  FuseWorker() : thread_([this] { loop(); }) {}
  ~FuseWorker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  void run(std::function<void()> job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = std::move(job);
      busy_ = true;
    }
    wake_.notify_all();
  }
  void wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return !busy_; });
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return quit_ || job_; });
      if (quit_) return;
      std::function<void()> job = std::move(job_);
      job_ = nullptr;
      lock.unlock();
      std::exception_ptr error;
      try {
        job();
      } catch (...) {
        error = std::current_exception();
      }
      job = nullptr;  // what it captured is released before the caller can return
      lock.lock();
      error_ = error;
      busy_ = false;
      done_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::function<void()> job_;
  bool busy_ = false, quit_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the rest is ready
};

void GuidedPlanner::FuseWorkerDeleter::operator()(FuseWorker* w) const { delete w; }

GuidedPlanner::GuidedPlanner(std::unique_ptr<Planner> base, const GuideOptions& options,
                             const mapping::OccupancyConfig& map, const world::CameraConfig& camera,
                             const MotionLimits& flight_limits)
    : base_(std::move(base)), options_(options), map_config_(map), camera_(camera), limits_(flight_limits) {
  if (!base_) throw error("the guide needs a base planner");
  options_.validate();
  if (options_.pixel_stride > 0) map_config_.pixel_stride = options_.pixel_stride;
  if (options_.map_height_m > 0) {
    // The band and a cell either side: the box's cells are counted from its centre cell down.
    const double need = options_.search.band_below_m + options_.search.band_above_m + 2 * map_config_.resolution_m;
    if (options_.map_height_m < need - 1e-9)
      throw error("guide.map_height_m (", options_.map_height_m, " m) must hold the flight band and a map cell either side: at least ",
                  need, " m");
    map_config_.size_m.z() = options_.map_height_m;
  }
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
  grid_ = GuideGrid();
  carrot_world_.reset();
  route_length_m_ = 0.0;
  avoid_.clear();
  frames_since_search_ = 0;
  frames_ = 0;
  last_search_s_ = -1e300;
  tracking_ = false;
  positions_.clear();
  escape_since_.reset();
  follow_since_.reset();
}

void GuidedPlanner::search(const Vec3& position, const Vec3& goal, bool keep_to_route) {
  grid_ = project_map(map_, position.z(), options_.search);
  const std::optional<GuideRoute> r = guide_search(grid_, position.head<2>(), goal.head<2>(), options_.search, avoid_,
                                                   keep_to_route ? route_ : std::vector<Vec2>());
  route_.clear();
  route_length_m_ = 0.0;
  if (!r) return;
  route_ = r->points;
  route_length_m_ = r->length_m;
}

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

void GuidedPlanner::fuse_frame(const PlanRequest& r) {
  map_.move_to(r.position_world);
  map_.fuse(*r.depth, camera_, pose_of(r.position_world, r.R_wb));
}

PlanResult GuidedPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(r, camera_.intrinsics.width, camera_.intrinsics.height);
  // This frame's fusion: now, or (guide.fuse_beside) on the worker while the base plans, after
  // every read of the map this frame makes.
  const bool fuse_now = frames_++ % options_.fuse_every_frames == 0;
  double map_ms = 0.0;
  if (fuse_now && !options_.fuse_beside) {
    const auto tm = std::chrono::steady_clock::now();
    fuse_frame(r);
    map_ms = ms_since(tm);
  }
  bool fused = fuse_now && !options_.fuse_beside;
  const auto fuse_before_return = [&] {
    if (fused) return;
    const auto tm = std::chrono::steady_clock::now();
    fuse_frame(r);
    map_ms = ms_since(tm);
    fused = true;
  };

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
    if (timed && options_.escape && !escape_since_ && !follow_since_ && stalled(r.time_s, p)) {
      stall = true;
      avoid_.push_back(p.head<2>());
      search(p, goal, /*keep_to_route=*/false);  // around the place just avoided, any way
      escape_since_ = r.time_s;
      tracking_ = false;  // the progress clock restarts after the escape
    }
    search_ms = ms_since(ts);
  }

  const std::optional<Carrot> c = carrot(p, goal);
  carrot_world_.reset();
  if (c) carrot_world_ = c->point;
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

  // The escape's result: a manoeuvre of the guide's own, looking at `look_yaw`.
  const auto manoeuvre_result = [&](const Quintic& q, double look_yaw) {
    if (fuse_now) fuse_before_return();
    PlanResult result;
    result.candidates.push_back(manoeuvre(PlanSource::kEscape, q));
    result.chosen = 0;
    result.look_yaw_rad = look_yaw;
    if (steer && options_.steer_yaw) result.steer_goal_body = carrot_body;
    result.stall = stall;
    result.parts.map_ms = map_ms;
    result.parts.search_ms = search_ms;
    result.latency_ms = ms_since(t0);
    return result;
  };
  if (escape_since_) {
    // A new route the camera faces needs no manoeuvre; else brake, turning, until slow and facing it.
    const double bearing = std::atan2(carrot_body.y(), carrot_body.x());
    const bool slow = r.velocity_body.norm() < options_.escape_speed_mps;
    const bool facing = std::abs(bearing) <= options_.escape_heading_deg * kPi / 180.0;
    if ((facing && (slow || stall)) || !timed || r.time_s - *escape_since_ >= options_.escape_max_s) {
      escape_since_.reset();
      if (timed && options_.escape_follow_m > 0) {
        follow_since_ = r.time_s;
        follow_travel_m_ = 0.0;
        follow_last_ = p;
      }
    } else {
      State start;
      start.velocity = r.velocity_body;
      start.acceleration = r.accel_body;
      return manoeuvre_result(brake_trajectory(start, limits_.max_accel_mps2), bearing);
    }
  }
  if (follow_since_) {
    follow_travel_m_ += (p - follow_last_).head<2>().norm();
    follow_last_ = p;
    if (!timed || follow_travel_m_ >= options_.escape_follow_m || r.time_s - *follow_since_ >= options_.escape_follow_max_s) {
      follow_since_.reset();
    } else if (const std::optional<Quintic> q = follow_route(r)) {
      const Vec3 end = q->position(q->duration());
      return manoeuvre_result(*q, std::atan2(end.y(), end.x()));
    } else {
      follow_since_.reset();  // nothing clear along the route: the base flies on (its check brakes)
    }
  }

  PlanRequest guided = r;
  if (steer) guided.goal_body = carrot_body;
  PlanResult result;
  if (fuse_now && !fused) {
    if (!worker_) worker_.reset(new FuseWorker);
    double beside_ms = 0.0;
    worker_->run([this, &r, &beside_ms] {
      const auto tm = std::chrono::steady_clock::now();
      fuse_frame(r);
      beside_ms = ms_since(tm);
    });
    try {
      result = base_->plan(guided);
    } catch (...) {
      try {
        worker_->wait();  // the job reads this frame: it ends before the frame does
      } catch (...) {
      }
      throw;
    }
    worker_->wait();
    map_ms = beside_ms;  // the fusion's own time, overlapping the base's (not a share of latency_ms)
  } else {
    result = base_->plan(guided);
  }
  if (steer && options_.steer_yaw) result.steer_goal_body = carrot_body;
  result.stall = result.stall || stall;
  result.parts.map_ms += map_ms;
  result.parts.search_ms += search_ms;
  result.latency_ms = ms_since(t0);
  return result;
}

}  // namespace saga::plan
