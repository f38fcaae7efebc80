#include "saga/plan/depth_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <utility>
#include <vector>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/error.hpp"
#include "saga/plan/arrival_planner.hpp"

namespace saga::plan {

namespace {

// The checks' camera in the body frame, and the depth frame it must have taken.
world::PinholeView body_view(const world::DepthImage& depth, const world::CameraConfig& camera) {
  world::PinholeView view = world::DepthCamera(camera).view(Pose{});
  if (depth.width != view.width || depth.height != view.height ||
      depth.depth.size() != static_cast<size_t>(view.width) * view.height)
    throw error("depth image is ", depth.width, "x", depth.height, ", the camera makes ", view.width, "x",
                view.height);
  return view;
}

// The surface point pixel (iu, iv) sees at depth d, in the optical frame.
Vec3 optical_point(const world::PinholeView& view, int iu, int iv, float d) {
  return Vec3(d * (iu + 0.5 - view.cx) / view.fx, d * (iv + 0.5 - view.cy) / view.fy, d);
}

// How many samples a path is checked at: at most 0.1 m apart, 30 to 2000.
int sample_count(const Quintic& path) {
  return std::clamp(static_cast<int>(std::ceil(path.max_speed() * path.duration() / 0.1)), 30, 2000);
}

}  // namespace

DepthFrameCheck::DepthFrameCheck(const world::DepthImage& depth, const world::CameraConfig& camera)
    : depth_(depth), view_(body_view(depth, camera)) {
  // Depth range of the hits in each tile: a surface point q of depth d is at least |d - z| from a
  // sample of depth z, so a tile whose range misses [z - c, z + c] holds none within c.
  tiles_u_ = (view_.width + kTile - 1) / kTile;
  const int tiles_v = (view_.height + kTile - 1) / kTile;
  tile_lo_.assign(static_cast<size_t>(tiles_u_ * tiles_v), std::numeric_limits<float>::infinity());
  tile_hi_.assign(tile_lo_.size(), -std::numeric_limits<float>::infinity());
  for (int iv = 0; iv < view_.height; ++iv)
    for (int iu = 0; iu < view_.width; ++iu) {
      const float d = depth.at(iu, iv);
      if (!world::DepthImage::is_hit(d)) continue;
      const size_t t = static_cast<size_t>((iv / kTile) * tiles_u_ + iu / kTile);
      tile_lo_[t] = std::min(tile_lo_[t], d);
      tile_hi_[t] = std::max(tile_hi_[t], d);
    }
}

bool DepthFrameCheck::path_clear(const Quintic& path, double clearance_m, double blind_radius_m, double reach_m) const {
  const world::PinholeView& view = view_;
  const Mat3 R_ob = view.R_wo.transpose();
  const double c2 = clearance_m * clearance_m;
  // Samples at most 0.1 m apart along the path, in the optical frame (x right, y down, z
  // forward); the cheap tests first, on every sample.
  const double T = path.duration();
  const int n = sample_count(path);
  const Vec3 start = path.position(0.0);
  std::vector<Vec3> samples;
  samples.reserve(static_cast<size_t>(n));
  for (int k = 1; k <= n; ++k) {
    const Vec3 p_body = path.position(T * k / n);
    const double from_start = (p_body - start).norm();
    if (from_start <= blind_radius_m || from_start > reach_m) continue;
    const Vec3 p = R_ob * (p_body - view.origin);
    if (!(p.z() > 0.0)) return false;  // behind the camera
    const double u = view.fx * p.x() / p.z() + view.cx, v = view.fy * p.y() / p.z() + view.cy;
    if (!(u >= 0 && v >= 0 && u < view.width && v < view.height)) return false;  // out of view
    const float seen = depth_.at(static_cast<int>(u), static_cast<int>(v));
    if (world::DepthImage::is_hit(seen) && seen < p.z()) return false;  // behind a surface: unknown
    samples.push_back(p);
  }
  for (const Vec3& p : samples) {
    // The pixels that can see the clearance sphere, clipped to the image: those of the box around
    // it (a convex set projects inside its corners' projections; a box reaching behind the
    // camera is everything on the sphere's side of the image).
    double u_lo = 0, u_hi = view.width - 1, v_lo = 0, v_hi = view.height - 1;
    if (p.z() > clearance_m) {
      u_lo = v_lo = 1e300;
      u_hi = v_hi = -1e300;
      for (int corner = 0; corner < 8; ++corner) {
        const Vec3 b = p + clearance_m * Vec3(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
        const double bu = view.fx * b.x() / b.z() + view.cx, bv = view.fy * b.y() / b.z() + view.cy;
        u_lo = std::min(u_lo, bu), u_hi = std::max(u_hi, bu), v_lo = std::min(v_lo, bv), v_hi = std::max(v_hi, bv);
      }
    }
    const int u0 = std::max(0, static_cast<int>(std::floor(u_lo)));
    const int u1 = std::min(view.width - 1, static_cast<int>(std::floor(u_hi)));
    const int v0 = std::max(0, static_cast<int>(std::floor(v_lo)));
    const int v1 = std::min(view.height - 1, static_cast<int>(std::floor(v_hi)));
    const float z_lo = static_cast<float>(p.z() - clearance_m), z_hi = static_cast<float>(p.z() + clearance_m);
    for (int tv = v0 / kTile; tv <= v1 / kTile; ++tv)
      for (int tu = u0 / kTile; tu <= u1 / kTile; ++tu) {
        const size_t t = static_cast<size_t>(tv * tiles_u_ + tu);
        if (tile_lo_[t] > z_hi || tile_hi_[t] < z_lo) continue;
        for (int iv = std::max(v0, tv * kTile); iv <= std::min(v1, tv * kTile + kTile - 1); ++iv)
          for (int iu = std::max(u0, tu * kTile); iu <= std::min(u1, tu * kTile + kTile - 1); ++iu) {
            const float d = depth_.at(iu, iv);
            if (!(d >= z_lo && d <= z_hi)) continue;  // no hit, or too far in depth alone
            if ((optical_point(view, iu, iv, d) - p).squaredNorm() < c2) return false;
          }
      }
  }
  return true;
}

bool path_clear_in_depth(const Quintic& path, const world::DepthImage& depth, const world::CameraConfig& camera,
                         double clearance_m, double blind_radius_m, double reach_m) {
  return DepthFrameCheck(depth, camera).path_clear(path, clearance_m, blind_radius_m, reach_m);
}

double NearField::distance(const Vec3& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Vec3& q : points_) best = std::min(best, (q - p).squaredNorm());
  return std::sqrt(best);
}

bool NearField::path_clear(const Quintic& path, double clearance_m, double blind_radius_m) const {
  if (points_.empty() || !(blind_radius_m > 0)) return true;
  const Vec3 start = path.position(0.0);
  const double need = std::min(clearance_m, distance(start) - kSlackM);
  if (!(need > 0)) return true;
  const double need2 = need * need;
  // The samples of DepthFrameCheck::path_clear, those it exempts.
  const double T = path.duration();
  const int n = sample_count(path);
  for (int k = 1; k <= n; ++k) {
    const Vec3 p = path.position(T * k / n);
    if ((p - start).norm() > blind_radius_m) continue;
    for (const Vec3& q : points_)
      if ((q - p).squaredNorm() < need2) return false;
  }
  return true;
}

std::vector<Vec3> surface_points(const world::DepthImage& depth, const world::CameraConfig& camera, double radius_m,
                                 double voxel_m, int stride) {
  const world::PinholeView view = body_view(depth, camera);
  if (!(voxel_m > 0)) throw error("surface_points: the voxel size must be > 0, got ", voxel_m);
  if (stride < 1) throw error("surface_points: the pixel stride must be >= 1, got ", stride);
  // Voxel keys of 21 bits per axis, offset so that +-2^20 voxels stay positive; then the first
  // point of each voxel (a key's ties sorted by pixel order).
  std::vector<Vec3> all;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;  // (key, index into all)
  const double r2 = radius_m * radius_m;
  for (int iv = 0; iv < view.height; iv += stride)
    for (int iu = 0; iu < view.width; iu += stride) {
      const float d = depth.at(iu, iv);
      if (!world::DepthImage::is_hit(d)) continue;
      const Vec3 p = view.origin + view.R_wo * optical_point(view, iu, iv, d);
      if (p.squaredNorm() > r2) continue;
      std::uint64_t key = 0;
      for (int a = 0; a < 3; ++a)
        key = (key << 21) | (static_cast<std::uint64_t>(std::floor(p[a] / voxel_m) + (1 << 20)) & ((1u << 21) - 1));
      keyed.emplace_back(key, static_cast<std::uint32_t>(all.size()));
      all.push_back(p);
    }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Vec3> points;
  for (size_t i = 0; i < keyed.size(); ++i)
    if (i == 0 || keyed[i].first != keyed[i - 1].first) points.push_back(all[keyed[i].second]);
  return points;
}

int open_side(const world::DepthImage& depth, int band_px, double range_m) {
  if (depth.width < 2 || depth.height < 1 || depth.depth.size() != static_cast<size_t>(depth.width) * depth.height)
    throw error("open_side: depth image is ", depth.width, "x", depth.height, " with ", depth.depth.size(), " pixels");
  const int mid = depth.height / 2;
  const int v0 = std::max(0, mid - band_px), v1 = std::min(depth.height - 1, mid + band_px);
  double left = 0, right = 0;
  const int half = depth.width / 2;
  for (int u = 0; u < depth.width; ++u) {
    double nearest = range_m;
    for (int v = v0; v <= v1; ++v) {
      const float d = depth.at(u, v);
      if (world::DepthImage::is_hit(d)) nearest = std::min(nearest, static_cast<double>(d));
    }
    if (u < half) left += nearest;
    else if (u >= depth.width - half) right += nearest;  // an odd width's middle column counts for neither
  }
  return left >= right ? 1 : -1;
}

Quintic brake_trajectory(const State& start, double max_accel_mps2, double step_s) {
  if (!(max_accel_mps2 > 0) || !(step_s > 0)) throw error("brake: acceleration limit and step must be > 0");
  if (!start.velocity.allFinite() || !start.acceleration.allFinite()) throw error("brake: non-finite start state");
  // Decelerate at the limit from the first instant (the controller takes the step in the
  // feed-forward): a stop that ramps its deceleration up from the current acceleration would,
  // replanned at every frame, keep restarting its ramp and hardly slow down. Near rest, no
  // harder than stops within a quarter second.
  State from = start;
  const double v0 = start.velocity.norm();
  const double A = v0 > 1e-6 ? std::min(max_accel_mps2, v0 / 0.25) : max_accel_mps2;
  if (v0 > 1e-6) from.acceleration = -A * start.velocity / v0;
  const double a_limit = A * (1 + 1e-9);
  const auto stop = [&from](double T) {
    State end;
    end.position = from.position + from.velocity * (T / 2) + from.acceleration * (T * T / 12);
    return Quintic(from, end, T);
  };
  // The speed falls as v0 + a0 t + c t^2 + d t^3; no duration below v0 / A (a constant
  // deceleration at the limit) can stay within it.
  double T = std::max(step_s, step_s * std::floor(v0 / A / step_s));
  for (int k = 0; k < 100000; ++k, T += step_s) {
    Quintic q = stop(T);
    if (q.max_acceleration() <= a_limit) return q;
  }
  return stop(T);  // unreachable for finite input: the acceleration falls as 1 / T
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
void choose_own(PlanResult& result, int anchor, const Quintic& q) {
  Candidate c;
  c.anchor = anchor;
  c.trajectory = q;
  c.terminal_body = q.state(q.duration());
  c.score = std::numeric_limits<double>::quiet_NaN();
  result.candidates.push_back(c);
  result.chosen = static_cast<int>(result.candidates.size()) - 1;
}

// The escapes' directions: yaw 0, +-15, +-30, +-40 deg by pitch 0, +-15 deg (body frame).
const std::vector<Vec3>& escape_directions() {
  static const std::vector<Vec3> directions = [] {
    std::vector<Vec3> d;
    for (double pitch : {0.0, 15.0, -15.0})
      for (double yaw : {0.0, 15.0, -15.0, 30.0, -30.0, 40.0, -40.0})
        d.push_back(primitive_rotation(deg2rad(yaw), deg2rad(pitch)) * Vec3::UnitX());
    return d;
  }();
  return directions;
}

}  // namespace

void CheckedPlanner::reset() {
  memory_.clear();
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
      const int anchor = result.best().anchor;
      if (anchor == kBrakeAnchor || !std::isfinite(r.time_s))
        previous_.reset();
      else if (anchor != kKeepAnchor)  // a kept path stays as it was first chosen
        previous_ = Flown{result.best().trajectory, r.R_wb, r.position_world, r.time_s};
    }
  } else {
    previous_.reset();
  }
  result.latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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
  const auto clear = [&](const Quintic& q) {
    return frame.path_clear(q, options_.clearance_m, options_.blind_radius_m, reach) &&
           (near == nullptr || near->path_clear(q, options_.clearance_m, options_.blind_radius_m));
  };
  // The base's candidates by score, its own choice first among equals.
  std::vector<size_t> order(result.candidates.size());
  std::iota(order.begin(), order.end(), size_t{0});
  const size_t base_choice = static_cast<size_t>(result.chosen);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const double sa = result.candidates[a].score, sb = result.candidates[b].score;
    if (sa != sb) return sa < sb;
    return a == base_choice && b != base_choice;
  });
  for (size_t i : order)
    if (clear(result.candidates[i].trajectory)) {
      result.chosen = static_cast<int>(i);
      turning_ = 0;
      return;
    }
  // The rest of the last path, while it reaches as far as an escape would: a brake begun at its
  // end would otherwise stop beyond what was checked.
  if (options_.keep_previous)
    if (const std::optional<Quintic> rest = previous_rest(r, stop_m() + options_.escape_m); rest && clear(*rest)) {
      choose_own(result, kKeepAnchor, *rest);
      turning_ = 0;
      return;
    }
  if (options_.escape_m > 0) {
    // Each escape reaches escape_m beyond the brake's stopping distance, so that it can swerve
    // instead of overshooting its end and coming back; nearest the base's choice first.
    const double escape_reach = options_.escape_m + stop_m();
    const Vec3 end = result.best().trajectory.position(result.best().trajectory.duration());
    const Vec3 toward = end.norm() > 1e-6 ? Vec3(end.normalized()) : Vec3(Vec3::UnitX());
    std::vector<std::pair<double, Vec3>> escapes;  // angle from `toward`, direction
    for (const Vec3& d : escape_directions()) escapes.emplace_back(std::acos(std::clamp(d.dot(toward), -1.0, 1.0)), d);
    std::stable_sort(escapes.begin(), escapes.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    const ArrivalOptions stop;
    for (const auto& e : escapes)
      if (const auto q = arrival_trajectory(start, escape_reach * e.second, limits_, stop); q && clear(*q)) {
        choose_own(result, kEscapeAnchor, *q);
        turning_ = 0;
        return;
      }
  }
  if (!options_.brake) return;
  choose_own(result, kBrakeAnchor, brake());
  // Nothing ahead is clear: look towards the more open side, over the band of rows a level
  // flight's paths cross (a sixth of the image either side of its middle).
  if (options_.look_deg > 0) {
    int side = open_side(*r.depth, r.depth->height / 6, camera_.max_range_m);
    if (options_.keep_turning) {
      if (turning_ == 0) turning_ = side;
      side = turning_;
    }
    result.look_yaw_rad = side * deg2rad(options_.look_deg);
  }
}

std::unique_ptr<Planner> with_check(std::unique_ptr<Planner> base, const Config& config, double speed_mps,
                                    bool force) {
  const CheckOptions options = read_check_options(config);
  if (!options.enabled && !force) return base;
  return std::make_unique<CheckedPlanner>(std::move(base), options, world::read_camera(config),
                                          flight_limits(config, speed_mps));
}

}  // namespace saga::plan
