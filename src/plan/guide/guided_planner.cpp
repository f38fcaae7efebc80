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
