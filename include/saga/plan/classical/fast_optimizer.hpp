#pragma once
// Fast-planner's B-spline optimisation (Zhou et al. 2019; docs/reference.md, Fast-planner): the searched path as
// a uniform cubic B-spline, refined by NLopt's LD_LBFGS over every control point but the first
// three (the start state) under
//   smoothness   lambda_smooth  sum |q_{i+3} - 3 q_{i+2} + 3 q_{i+1} - q_i|^2
//   distance     lambda_dist    sum (d - d0)^2 where the ESDF distance d of a control point < d0
//   feasibility  lambda_feas    per axis (v^2 - v_max^2)^2 and (a^2 - a_max^2)^2 beyond the limits
//   end point    lambda_end     |p(T) - the searched end|^2
// (analytic gradients, the ESDF's trilinear one for the distance), at most max_evaluations (and
// max_time_s when > 0; 0 keeps flights deterministic). Then time re-allocation: while a limit is
// exceeded, the knot span is stretched by min(1.1, max(v / v_max, sqrt(a / a_max))) and the path
// fitted again from the same start state (at most 3 passes).
#include "saga/core/bspline.hpp"
#include "saga/mapping/local_esdf.hpp"
#include "saga/plan/classical/options.hpp"

namespace saga::plan {

class FastOptimizer {
 public:
  FastOptimizer(const FastOptions& options, const mapping::LocalEsdf& esdf);

  // The weighted cost of control points `q` (knot span ts) with the end-point target `end`, and
  // its gradient with respect to every control point (zero for the first three) when asked.
  double cost(const std::vector<Vec3>& q, double ts, const Vec3& end, std::vector<Vec3>* gradient) const;
  // Optimises the control points of `initial` (its end position is the end-point target), then
  // re-allocates time; `evaluations` (optional) counts the cost evaluations.
  UniformBspline optimise(const UniformBspline& initial, int* evaluations = nullptr) const;
  // The time re-allocation alone.
  UniformBspline reallocate(const UniformBspline& b) const;

 private:
  FastOptions options_;
  const mapping::LocalEsdf& esdf_;
};

}  // namespace saga::plan
