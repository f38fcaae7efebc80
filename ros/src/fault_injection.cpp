#include "saga_ros/fault_injection.hpp"

#include <cstdio>
#include <stdexcept>

#include "saga/core/error.hpp"

namespace saga::ros_bridge {

ThrowingPlanner::ThrowingPlanner(std::unique_ptr<plan::Planner> base, long long first, long long count)
    : base_(std::move(base)), first_(first), count_(count) {}

plan::PlanResult ThrowingPlanner::plan(const plan::PlanRequest& request) {
  const long long k = calls_++;
  if (k >= first_ && k < first_ + count_)
    throw std::runtime_error("injected fault (~inject_planner_throw): plan " + std::to_string(k) + " throws");
  return base_->plan(request);
}

std::unique_ptr<plan::Planner> inject_planner_throw(std::unique_ptr<plan::Planner> base, const std::string& spec) {
  if (spec.empty()) return base;
  long long first = -1, count = 0;
  char tail = 0;
  if (std::sscanf(spec.c_str(), "%lld,%lld%c", &first, &count, &tail) != 2 || first < 0 || count < 1)
    throw error("~inject_planner_throw must be FIRST,COUNT (FIRST >= 0, COUNT >= 1), got '", spec, "'");
  return std::make_unique<ThrowingPlanner>(std::move(base), first, count);
}

}  // namespace saga::ros_bridge
