#include "saga/plan/arrival_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "saga/core/error.hpp"

namespace saga::plan {

void ArrivalOptions::validate() const {
  if (!(radius_m > 0) || !std::isfinite(radius_m)) throw error("arrival.radius_m must be > 0, got ", radius_m);
  if (!(clearance_m >= 0) || !std::isfinite(clearance_m))
    throw error("arrival.clearance_m must be >= 0, got ", clearance_m);
  if (!(blind_radius_m >= 0) || !std::isfinite(blind_radius_m))
    throw error("arrival.blind_radius_m must be >= 0, got ", blind_radius_m);
  if (!(duration_step_s > 0) || !(max_duration_s >= duration_step_s) || !std::isfinite(max_duration_s))
    throw error("arrival: duration_step_s must be > 0 and max_duration_s >= it, got ", duration_step_s, " and ",
                max_duration_s);
}

ArrivalOptions read_arrival_options(const Config& config) {
  ArrivalOptions o;
  SectionReader(config.section("arrival"), config.source() + ": arrival")
      .field("enabled", o.enabled)
      .field("radius_m", o.radius_m)
      .field("clearance_m", o.clearance_m)
      .field("blind_radius_m", o.blind_radius_m)
      .field("duration_step_s", o.duration_step_s)
      .field("max_duration_s", o.max_duration_s)
      .finish();
  o.validate();
  return o;
}

bool path_clear_in_depth(const Quintic& path, const world::DepthImage& depth, const world::CameraConfig& camera,
                         double clearance_m, double blind_radius_m) {
  const world::PinholeView view = world::DepthCamera(camera).view(Pose{});  // the body frame's camera
  if (depth.width != view.width || depth.height != view.height ||
      depth.depth.size() != static_cast<size_t>(view.width) * view.height)
    throw error("depth image is ", depth.width, "x", depth.height, ", the camera makes ", view.width, "x", view.height);
  const Mat3 R_ob = view.R_wo.transpose();
  const double c2 = clearance_m * clearance_m;
  // Samples at most 0.1 m apart along the path, in the optical frame (x right, y down, z
  // forward); the cheap tests first, on every sample.
  const double T = path.duration();
  const int n = std::clamp(static_cast<int>(std::ceil(path.max_speed() * T / 0.1)), 30, 2000);
  const Vec3 start = path.position(0.0);
  std::vector<Vec3> samples;
  samples.reserve(static_cast<size_t>(n));
  for (int k = 1; k <= n; ++k) {
    const Vec3 p_body = path.position(T * k / n);
    if ((p_body - start).norm() <= blind_radius_m) continue;
    const Vec3 p = R_ob * (p_body - view.origin);
    if (!(p.z() > 0.0)) return false;  // behind the camera
    const double u = view.fx * p.x() / p.z() + view.cx, v = view.fy * p.y() / p.z() + view.cy;
    if (!(u >= 0 && v >= 0 && u < view.width && v < view.height)) return false;  // out of view
    const float seen = depth.at(static_cast<int>(u), static_cast<int>(v));
    if (world::DepthImage::is_hit(seen) && seen < p.z()) return false;  // behind a surface: unknown
    samples.push_back(p);
  }
  // Depth range of the hits in each 8 x 8 tile: a surface point q of depth d is at least |d - z|
  // from a sample of depth z, so a tile whose range misses [z - c, z + c] holds none within c.
  constexpr int kTile = 8;
  const int tiles_u = (view.width + kTile - 1) / kTile, tiles_v = (view.height + kTile - 1) / kTile;
  std::vector<float> tile_lo(static_cast<size_t>(tiles_u * tiles_v), std::numeric_limits<float>::infinity());
  std::vector<float> tile_hi(tile_lo.size(), -std::numeric_limits<float>::infinity());
  for (int iv = 0; iv < view.height; ++iv)
    for (int iu = 0; iu < view.width; ++iu) {
      const float d = depth.at(iu, iv);
      if (!world::DepthImage::is_hit(d)) continue;
      const size_t t = static_cast<size_t>((iv / kTile) * tiles_u + iu / kTile);
      tile_lo[t] = std::min(tile_lo[t], d);
      tile_hi[t] = std::max(tile_hi[t], d);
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
        const size_t t = static_cast<size_t>(tv * tiles_u + tu);
        if (tile_lo[t] > z_hi || tile_hi[t] < z_lo) continue;
        for (int iv = std::max(v0, tv * kTile); iv <= std::min(v1, tv * kTile + kTile - 1); ++iv)
          for (int iu = std::max(u0, tu * kTile); iu <= std::min(u1, tu * kTile + kTile - 1); ++iu) {
            const float d = depth.at(iu, iv);
            if (!(d >= z_lo && d <= z_hi)) continue;  // no hit, or too far in depth alone
            const Vec3 q(d * (iu + 0.5 - view.cx) / view.fx, d * (iv + 0.5 - view.cy) / view.fy, d);
            if ((q - p).squaredNorm() < c2) return false;
          }
      }
  }
  return true;
}

std::optional<Quintic> arrival_trajectory(const State& start, const Vec3& goal_body, const MotionLimits& limits,
                                          const ArrivalOptions& options) {
  State end;
  end.position = goal_body;
  // A start already beyond a limit (tracking overshoot) may keep to its own speed or acceleration.
  const double v_limit = std::max(limits.max_speed_mps, start.velocity.norm());
  const double a_limit = std::max(limits.max_accel_mps2, start.acceleration.norm());
  // No duration shorter than the straight distance at full speed can stay within the speed limit.
  const double step = options.duration_step_s;
  const double lower = std::max(step, step * std::floor((goal_body - start.position).norm() / v_limit / step));
  const auto sampled_within = [&](const Quintic& q) {  // a cheap necessary condition first
    for (int k = 1; k < 8; ++k) {
      const double t = q.duration() * k / 8;
      if (q.velocity(t).norm() > v_limit || q.acceleration(t).norm() > a_limit) return false;
    }
    return true;
  };
  for (double T = lower; T <= options.max_duration_s + 1e-9; T += step) {
    Quintic q(start, end, T);
    if (sampled_within(q) && q.max_speed() <= v_limit && q.max_acceleration() <= a_limit) return q;
  }
  return std::nullopt;
}

ArrivalPlanner::ArrivalPlanner(std::unique_ptr<Planner> base, const ArrivalOptions& options,
                               const MotionLimits& flight_limits, const world::CameraConfig& camera)
    : base_(std::move(base)), options_(options), limits_(flight_limits), camera_(camera) {
  if (!base_) throw error("the arrival planner needs a base planner");
  options_.validate();
  limits_.validate();
  camera_.validate();
}

PlanResult ArrivalPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  if (options_.enabled && r.goal_body.allFinite() && r.velocity_body.allFinite() && r.accel_body.allFinite() &&
      r.goal_body.norm() <= options_.radius_m && r.goal_body.norm() >= 1e-3) {
    if (r.depth == nullptr) throw error("plan request has no depth image");
    State start;
    start.velocity = r.velocity_body;
    start.acceleration = r.accel_body;
    if (auto q = arrival_trajectory(start, r.goal_body, limits_, options_);
        q && path_clear_in_depth(*q, *r.depth, camera_, options_.clearance_m, options_.blind_radius_m)) {
      PlanResult result;
      Candidate c;
      c.anchor = kArrivalAnchor;
      c.terminal_body.position = r.goal_body;
      c.trajectory = *q;
      result.candidates.push_back(c);
      result.chosen = 0;
      result.latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      return result;
    }
  }
  PlanResult result = base_->plan(r);  // validates the request as it always does
  // The whole step, the arrival check included.
  result.latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

std::unique_ptr<Planner> with_arrival(std::unique_ptr<Planner> base, const Config& config, double speed_mps) {
  const ArrivalOptions options = read_arrival_options(config);
  if (!options.enabled) return base;
  const MotionLimits trained = read_motion_limits(config);
  if (speed_mps < 0.0 || !std::isfinite(speed_mps)) throw error("planner speed must be >= 0 m/s, got ", speed_mps);
  const double ratio = speed_mps > 0.0 ? speed_mps / trained.max_speed_mps : 1.0;
  return std::make_unique<ArrivalPlanner>(std::move(base), options, trained.scaled(ratio), world::read_camera(config));
}

}  // namespace saga::plan
