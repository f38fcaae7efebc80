#pragma once
// The stand-in planners the plan tests wrap: each is what a wrapper under test needs beneath it.
#include <string>
#include <utility>
#include <vector>

#include "saga/core/error.hpp"
#include "saga/core/quintic.hpp"
#include "saga/plan/planner.hpp"
#include "support/scenes.hpp"

namespace saga::plan::testing {

// Straight candidates to the given ends, scored as given, the lowest chosen; none when `ends` is
// empty (the stack's wrappers are then what is under test). Asks for a depth frame, as every
// planner does.
class ScriptedPlanner final : public Planner {
 public:
  ScriptedPlanner() = default;
  explicit ScriptedPlanner(std::vector<std::pair<Vec3, double>> ends) : ends_(std::move(ends)) {}
  PlanResult plan(const PlanRequest& r) override {
    if (r.depth == nullptr) throw error("scripted planner: no depth image");
    PlanResult res;
    for (size_t i = 0; i < ends_.size(); ++i) {
      Candidate c;
      c.anchor = static_cast<int>(i);
      c.trajectory = straight(ends_[i].first);
      c.score = ends_[i].second;
      res.candidates.push_back(c);
      if (res.chosen < 0 || c.score < res.candidates[static_cast<size_t>(res.chosen)].score) res.chosen = static_cast<int>(i);
    }
    return res;
  }
  std::string name() const override { return "scripted"; }

 private:
  std::vector<std::pair<Vec3, double>> ends_;
};

// Always its one candidate, anchor 7: 4 m ahead in 2 s, arriving at 2 m/s.
class FixedPlanner final : public Planner {
 public:
  PlanResult plan(const PlanRequest& r) override {
    if (!r.velocity_body.allFinite()) throw error("fixed planner: state must be finite");
    PlanResult res;
    Candidate c;
    c.anchor = 7;
    c.trajectory = Quintic(State{}, State{Vec3(4, 0, 0), Vec3(2, 0, 0), Vec3::Zero()}, 2.0);
    res.candidates.push_back(c);
    res.chosen = 0;
    return res;
  }
  std::string name() const override { return "fixed"; }
};

// Keeps the frame it was given, and answers nothing.
class FrameRecorder final : public Planner {
 public:
  PlanResult plan(const PlanRequest& r) override {
    seen = *r.depth;
    return {};
  }
  std::string name() const override { return "recording"; }
  world::DepthImage seen;
};

}  // namespace saga::plan::testing
