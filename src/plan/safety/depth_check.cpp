#include "saga/plan/safety/depth_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <utility>
#include <vector>

#include "saga/core/error.hpp"
#include "saga/core/stopwatch.hpp"

namespace saga::plan {

const char* to_string(CheckState s) {
  switch (s) {
    case CheckState::kIdle: return "idle";
    case CheckState::kLattice: return "lattice";
    case CheckState::kKeep: return "keep";
    case CheckState::kEscape: return "escape";
    case CheckState::kBrake: return "brake";
    case CheckState::kBaseChoice: return "base_choice";
  }
  return "?";
}

void CheckOptions::validate() const {
  if (!(clearance_m >= 0) || !std::isfinite(clearance_m))
    throw error("check.clearance_m must be >= 0, got ", clearance_m);
  if (!(blind_radius_m >= 0) || !std::isfinite(blind_radius_m))
    throw error("check.blind_radius_m must be >= 0, got ", blind_radius_m);
  if (!(escape_m >= 0) || !std::isfinite(escape_m)) throw error("check.escape_m must be >= 0, got ", escape_m);
  if (!(reach_m >= 0) || !std::isfinite(reach_m)) throw error("check.reach_m must be >= 0 (0 = the whole path), got ", reach_m);
  if (!(look_deg >= 0 && look_deg <= 180)) throw error("check.look_deg must be in [0, 180], got ", look_deg);
  if (memory_frames < 0 || memory_frames > 1000)
    throw error("check.memory_frames must be in [0, 1000] (0 = none), got ", memory_frames);
}

CheckOptions read_check_options(const Config& config) {
  CheckOptions o;
  SectionReader(config.section("check"), config.source() + ": check")
      .field("enabled", o.enabled)
      .field("clearance_m", o.clearance_m)
      .field("blind_radius_m", o.blind_radius_m)
      .field("brake", o.brake)
      .field("escape_m", o.escape_m)
      .field("reach_m", o.reach_m)
      .field("look_deg", o.look_deg)
      .field("memory_frames", o.memory_frames)
      .field("keep_turning", o.keep_turning)
      .field("keep_previous", o.keep_previous)
      .finish();
  o.validate();
  return o;
}

CheckedPlanner::CheckedPlanner(std::unique_ptr<Planner> base, const CheckOptions& options,
                               const world::CameraConfig& camera, const MotionLimits& flight_limits)
    : base_(std::move(base)), options_(options), camera_(camera), limits_(flight_limits) {
  if (!base_) throw error("the checked planner needs a base planner");
  limits_.validate();
  options_.validate();
  camera_.validate();
}

namespace {

// Appends a manoeuvre of the check's own (not one of the base's candidates) and chooses it.
void choose_own(PlanResult& result, PlanSource source, const Quintic& q) {
  result.candidates.push_back(manoeuvre(source, q));
  result.chosen = static_cast<int>(result.candidates.size()) - 1;
}

}  // namespace

void CheckedPlanner::reset() {
  memory_.clear();
  state_ = CheckState::kIdle;
  base_verdict_ = PathVerdict::kClear;
  turning_ = 0;
  previous_.reset();
  base_->reset();
}

void CheckedPlanner::remember(const PlanRequest& r) {
  if (!r.position_world.allFinite() || !r.R_wb.allFinite())
    throw error("plan request: the check's memory needs a finite position_world and R_wb");
  std::vector<Vec3> points = surface_points(*r.depth, camera_, kMemoryRadiusM, kMemoryVoxelM, kMemoryStride);
  for (Vec3& p : points) p = r.position_world + r.R_wb * p;
  memory_.push_back(std::move(points));
  while (memory_.size() > static_cast<size_t>(options_.memory_frames)) memory_.pop_front();
}

NearField CheckedPlanner::near_field(const PlanRequest& r) const {
  // A point matters when it is within the clearance of a sample within the blind radius.
  const double reach = options_.blind_radius_m + options_.clearance_m;
  const Mat3 R_bw = r.R_wb.transpose();
  std::vector<Vec3> near;
  for (const auto& frame : memory_)
    for (const Vec3& p : frame)
      if ((p - r.position_world).squaredNorm() <= reach * reach) near.push_back(R_bw * (p - r.position_world));
  return NearField(std::move(near));
}

std::optional<Quintic> CheckedPlanner::previous_rest(const PlanRequest& r, double min_length_m) const {
  constexpr double kPositionTolM = 0.1, kVelocityTolMps = 0.25;
  if (!previous_ || !std::isfinite(r.time_s)) return std::nullopt;
  const Flown& f = *previous_;
  const double tau = r.time_s - f.t0, rest = f.body.duration() - tau;
  if (!(tau >= 0.0) || !(rest > 0.0)) return std::nullopt;
  // Into this request's body frame, from its start.
  const Mat3 R_bw = r.R_wb.transpose(), R = R_bw * f.R_wb;
  const auto at = [&](double t) {
    State s;
    s.position = R_bw * (f.origin + f.R_wb * f.body.position(t) - r.position_world);
    s.velocity = R * f.body.velocity(t);
    s.acceleration = R * f.body.acceleration(t);
    return s;
  };
  const State now = at(tau), end = at(f.body.duration());
  if (now.position.norm() > kPositionTolM || (now.velocity - r.velocity_body).norm() > kVelocityTolMps)
    return std::nullopt;  // not flying it any more (another planner chose, or the vehicle strayed off)
  if ((end.position - now.position).norm() < min_length_m) return std::nullopt;
  State start;
  start.velocity = r.velocity_body;
  start.acceleration = r.accel_body;
  return Quintic(start, end, rest);
}

PlanResult CheckedPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result = base_->plan(r);  // validates the request, the depth image's presence included
  if (options_.memory_frames > 0) remember(r);
  if (result.status == PlanStatus::kOk && !result.candidates.empty()) {
    const std::optional<NearField> near = options_.memory_frames > 0 ? std::optional(near_field(r)) : std::nullopt;
    choose(result, r, near ? &*near : nullptr);
    if (options_.keep_previous) {  // only then is it read
      if (state_ == CheckState::kBrake || !std::isfinite(r.time_s))
        previous_.reset();
      else if (state_ != CheckState::kKeep)  // a kept path stays as it was first chosen
        previous_ = Flown{result.best().trajectory.quintic(), r.R_wb, r.position_world, r.time_s};
    }
  } else {
    previous_.reset();
  }
  result.latency_ms = ms_since(t0);
  return result;
}

void CheckedPlanner::choose(PlanResult& result, const PlanRequest& r, const NearField* near) {
  State start;
  start.velocity = r.velocity_body;
  start.acceleration = r.accel_body;
  std::optional<Quintic> brake_q;  // made when first needed: most frames fly a candidate
  const auto brake = [&]() -> const Quintic& {
    if (!brake_q) brake_q = brake_trajectory(start, limits_.max_accel_mps2);
    return *brake_q;
  };
  const auto stop_m = [&] { return brake().position(brake().duration()).norm(); };
  const double reach = options_.reach_m > 0 ? stop_m() + options_.reach_m : std::numeric_limits<double>::infinity();
  const DepthFrameCheck frame(*r.depth, camera_);
  const auto check = [&](const Quintic& q) {
    const PathVerdict v = frame.check(q, options_.clearance_m, options_.blind_radius_m, reach);
    if (v != PathVerdict::kClear || near == nullptr) return v;
    return near->check(q, options_.clearance_m, options_.blind_radius_m);
  };
  const auto enter = [&](CheckState s) {
    state_ = s;
    if (s != CheckState::kBrake && s != CheckState::kBaseChoice) turning_ = 0;
  };
  // kLattice: the base's candidates by score, its own choice first among equals.
  std::vector<size_t> order(result.candidates.size());
  std::iota(order.begin(), order.end(), size_t{0});
  const size_t base_choice = static_cast<size_t>(result.chosen);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const double sa = result.candidates[a].score, sb = result.candidates[b].score;
    if (sa != sb) return sa < sb;
    return a == base_choice && b != base_choice;
  });
  base_verdict_ = PathVerdict::kClear;
  for (size_t i : order) {
    const PathVerdict v = check(result.candidates[i].trajectory.quintic());
    if (i == base_choice) base_verdict_ = v;
    if (v == PathVerdict::kClear) {
      result.chosen = static_cast<int>(i);
      enter(CheckState::kLattice);
      return;
    }
  }
  // kKeep: the rest of the last path, while it reaches as far as an escape would (a brake begun
  // at its end would otherwise stop beyond what was checked).
  if (options_.keep_previous)
    if (const std::optional<Quintic> rest = previous_rest(r, stop_m() + options_.escape_m);
        rest && check(*rest) == PathVerdict::kClear) {
      choose_own(result, PlanSource::kKeep, *rest);
      enter(CheckState::kKeep);
      return;
    }
  // kEscape: each reaches escape_m beyond the brake's stopping distance, so that it can swerve
  // instead of overshooting its end and coming back; nearest the base's choice first.
  if (options_.escape_m > 0) {
    const double escape_reach = options_.escape_m + stop_m();
    const Quintic& chosen = result.best().trajectory.quintic();
    for (const Vec3& direction : escape_directions(chosen.position(chosen.duration())))
      if (const auto q = arrival_trajectory(start, escape_reach * direction, limits_);
          q && check(*q) == PathVerdict::kClear) {
        choose_own(result, PlanSource::kEscape, *q);
        enter(CheckState::kEscape);
        return;
      }
  }
  if (!options_.brake) {
    enter(CheckState::kBaseChoice);
    return;
  }
  // kBrake, looking towards the more open side, over the band of rows a level flight's paths
  // cross (a sixth of the image either side of its middle).
  choose_own(result, PlanSource::kBrake, brake());
  enter(CheckState::kBrake);
  if (options_.look_deg > 0) {
    int side = open_side(*r.depth, r.depth->height / 6, camera_.max_range_m);
    if (options_.keep_turning) {
      if (turning_ == 0) turning_ = side;
      side = turning_;
    }
    result.look_yaw_rad = side * deg2rad(options_.look_deg);
  }
}

}  // namespace saga::plan
