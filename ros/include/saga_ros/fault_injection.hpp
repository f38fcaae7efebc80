#pragma once
// A test hook of saga_node (~inject_planner_throw "FIRST,COUNT", off by default): the planner
// throws on its plans FIRST .. FIRST + COUNT - 1 (counted from 0 since the node started), as a
// planner with a bug or a runtime that fails would. The node must keep commanding a safe
// trajectory (it brakes along its path) and fly on once plans come again (ros/test).
#include <memory>
#include <string>

#include "saga/plan/planner.hpp"

namespace saga::ros_bridge {

class ThrowingPlanner final : public plan::Planner {
 public:
  ThrowingPlanner(std::unique_ptr<plan::Planner> base, long long first, long long count);
  plan::PlanResult plan(const plan::PlanRequest& request) override;
  std::string name() const override { return base_->name(); }
  void reset() override { base_->reset(); }

 private:
  std::unique_ptr<plan::Planner> base_;
  long long first_, count_, calls_ = 0;
};

// "FIRST,COUNT" -> the planner wrapped; "" -> `base` as it is. Throws saga::Error naming a
// malformed value (two integers, FIRST >= 0, COUNT >= 1).
std::unique_ptr<plan::Planner> inject_planner_throw(std::unique_ptr<plan::Planner> base, const std::string& spec);

}  // namespace saga::ros_bridge
