#pragma once
// The one Planner interface of every planner, learned and classical, so that the benchmark
// treats them alike; the request and the result in their own headers (ruckig's input, output
// and result behind one facade; OMPL's solve()).
#include <string>

#include "saga/plan/request.hpp"
#include "saga/plan/result.hpp"

namespace saga::plan {

class Planner {
 public:
  virtual ~Planner() = default;
  // Throws saga::Error for invalid input (wrong image size, NaN/inf, goal at the vehicle);
  // expected outcomes come back in PlanResult::status.
  virtual PlanResult plan(const PlanRequest& request) = 0;
  virtual std::string name() const = 0;
  // Forget everything remembered from earlier requests: a new flight begins (a planner with no
  // memory has nothing to do; wrappers pass it on to their base).
  virtual void reset() {}
};

}  // namespace saga::plan
