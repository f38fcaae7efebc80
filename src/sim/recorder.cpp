#include "saga/sim/recorder.hpp"

#include "saga/core/error.hpp"

namespace saga::sim {

RecordingPlanner::RecordingPlanner(std::unique_ptr<plan::Planner> base, int every, std::vector<PlannedState>* out)
    : base_(std::move(base)), every_(every), out_(out) {
  if (!base_) throw error("RecordingPlanner needs a planner to pass the requests to");
  if (!out_) throw error("RecordingPlanner needs a list to record into");
  if (every_ < 1) throw error("RecordingPlanner keeps every n-th request, n >= 1; got ", every_);
}

plan::PlanResult RecordingPlanner::plan(const plan::PlanRequest& r) {
  // The base validates the request; only what it accepted is kept.
  plan::PlanResult result = base_->plan(r);
  if (count_++ % every_ == 0 && r.depth != nullptr) {
    PlannedState s;
    s.time_s = r.time_s;
    s.position_world = r.position_world;
    s.R_wb = r.R_wb;
    s.velocity_body = r.velocity_body;
    s.accel_body = r.accel_body;
    s.goal_body = r.goal_body;
    s.depth = *r.depth;
    out_->push_back(std::move(s));
  }
  return result;
}

void RecordingPlanner::reset() {
  count_ = 0;
  base_->reset();
}

}  // namespace saga::sim
