#include "saga/plan/planner.hpp"

#include <cmath>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/plan/speed_scale.hpp"

namespace saga::plan {

std::string to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kNoFeasibleCandidate: return "no_feasible_candidate";
    case PlanStatus::kPlannerError: return "planner_error";
  }
  return "?";
}

const char* to_string(PlanSource s) {
  switch (s) {
    case PlanSource::kLattice: return "lattice";
    case PlanSource::kArrival: return "arrival";
    case PlanSource::kKeep: return "keep";
    case PlanSource::kEscape: return "escape";
    case PlanSource::kBrake: return "brake";
    case PlanSource::kSpline: return "spline";
  }
  return "?";
}

Candidate manoeuvre(PlanSource source, const Trajectory& t) {
  Candidate c;
  c.source = source;
  c.anchor = -1;
  c.trajectory = t;
  c.terminal_body = t.state(t.duration());
  c.score = std::numeric_limits<double>::quiet_NaN();
  return c;
}

SpeedScale SpeedScale::of(const MotionLimits& trained, double speed_mps) {
  trained.validate();
  if (speed_mps < 0.0 || !std::isfinite(speed_mps))
    throw error("planner speed must be >= 0 m/s (0 = the training speed), got ", speed_mps);
  SpeedScale s;
  s.ratio = speed_mps > 0.0 ? speed_mps / trained.max_speed_mps : 1.0;
  s.limits = trained.scaled(s.ratio);
  return s;
}

void validate(const PlanRequest& r, int width, int height) {
  if (width > 0) {
    if (r.depth == nullptr) throw error("plan request has no depth image");
    const world::DepthImage& d = *r.depth;
    if (d.width != width || d.height != height || d.depth.size() != static_cast<size_t>(d.width) * d.height)
      throw error("depth image is ", d.width, "x", d.height, ", the planner expects ", width, "x", height);
    for (size_t k = 0; k < d.depth.size(); ++k) {
      const float v = d.depth[k];
      if (std::isnan(v) || v == -std::numeric_limits<float>::infinity() || v < 0.0f)
        throw error("depth pixel ", k % d.width, ",", k / d.width, " is ", v,
                    " (expected a depth >= 0 m, or +inf for no return)");
    }
  }
  if (!r.velocity_body.allFinite() || !r.accel_body.allFinite())
    throw error("vehicle state must be finite: velocity (", r.velocity_body.transpose(), "), acceleration (",
                r.accel_body.transpose(), ")");
  if (!r.position_world.allFinite() || !r.R_wb.allFinite())
    throw error("vehicle pose must be finite: position (", r.position_world.transpose(), "), attitude R_wb (",
                r.R_wb.row(0), "; ", r.R_wb.row(1), "; ", r.R_wb.row(2), ")");
  if (!r.goal_body.allFinite()) throw error("goal must be finite, got (", r.goal_body.transpose(), ")");
  if (r.goal_body.norm() < 1e-3) throw error("goal is at the vehicle (", r.goal_body.norm(), " m away): nothing to plan");
}

}  // namespace saga::plan
