#include "saga/plan/classical/ego_optimizer.hpp"

#include <lbfgs.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "saga/core/error.hpp"
#include "saga/core/stopwatch.hpp"
#include "saga/plan/classical/map_checks.hpp"

namespace saga::plan {

namespace {
constexpr int kOrder = 3;  // the fixed control points at each end
}  // namespace

EgoOptimizer::EgoOptimizer(const EgoOptions& options, const mapping::OccupancyMap& map) : options_(options), map_(map) {
  options_.validate();
}

double EgoOptimizer::cost(const std::vector<Vec3>& q, double ts, std::vector<Vec3>* gradient) const {
  const int n = static_cast<int>(q.size());
  std::vector<Vec3> g(q.size(), Vec3::Zero());
  const auto variable = [n](int i) { return i >= kOrder && i < n - kOrder; };
  // Smoothness: the jerk control points (up to 1 / ts^3).
  double smooth = 0;
  std::vector<Vec3> gs(q.size(), Vec3::Zero());
  for (int i = 0; i + 3 < n; ++i) {
    const Vec3 j = q[i + 3] - 3 * q[i + 2] + 3 * q[i + 1] - q[i];
    smooth += j.squaredNorm();
    gs[i + 3] += 2 * j, gs[i + 2] -= 6 * j, gs[i + 1] += 6 * j, gs[i] -= 2 * j;
  }
  // Collision: the pairs of the free control points.
  double collision = 0;
  std::vector<Vec3> gc(q.size(), Vec3::Zero());
  const double sf = options_.clearance_m;
  for (int i = kOrder; i < n - kOrder && i < static_cast<int>(pairs_.size()); ++i)
    for (const ObstaclePair& pv : pairs_[static_cast<size_t>(i)]) {
      const double c = sf - (q[i] - pv.p).dot(pv.v);
      if (c <= 0) continue;
      double dj;
      if (c < sf) {
        collision += c * c * c;
        dj = 3 * c * c;
      } else {
        collision += 3 * sf * c * c - 3 * sf * sf * c + sf * sf * sf;
        dj = 6 * sf * c - 3 * sf * sf;
      }
      gc[i] -= dj * pv.v;  // dc/dq = -v
    }
  // Feasibility per axis, of the velocity and acceleration control points.
  double feasible = 0;
  std::vector<Vec3> gf(q.size(), Vec3::Zero());
  const double vm = options_.max_vel_mps, am = options_.max_acc_mps2, ts2 = ts * ts;
  for (int i = 0; i + 1 < n; ++i) {
    const Vec3 v = (q[i + 1] - q[i]) / ts;
    for (int k = 0; k < 3; ++k) {
      const double excess = std::abs(v(k)) - vm;
      if (excess <= 0) continue;
      feasible += excess * excess / ts2;
      const double d = 2 * excess / ts2 * (v(k) > 0 ? 1.0 : -1.0) / ts;
      gf[i + 1](k) += d, gf[i](k) -= d;
    }
  }
  for (int i = 0; i + 2 < n; ++i) {
    const Vec3 a = (q[i + 2] - 2 * q[i + 1] + q[i]) / ts2;
    for (int k = 0; k < 3; ++k) {
      const double excess = std::abs(a(k)) - am;
      if (excess <= 0) continue;
      feasible += excess * excess;
      const double d = 2 * excess * (a(k) > 0 ? 1.0 : -1.0) / ts2;
      gf[i + 2](k) += d, gf[i + 1](k) -= 2 * d, gf[i](k) += d;
    }
  }
  if (gradient) {
    gradient->assign(q.size(), Vec3::Zero());
    for (int i = 0; i < n; ++i)
      if (variable(i))
        (*gradient)[i] = options_.lambda_smooth * gs[i] + options_.lambda_collision * gc[i] +
                         options_.lambda_feasibility * gf[i];
  }
  return options_.lambda_smooth * smooth + options_.lambda_collision * collision + options_.lambda_feasibility * feasible;
}

bool EgoOptimizer::collides(const UniformBspline& b) const {
  return first_blocked(map_, b, 0.0, b.duration(), 2).has_value();
}

int EgoOptimizer::add_pairs(const std::vector<Vec3>& q, double ts) {
  const int n = static_cast<int>(q.size());
  if (static_cast<int>(pairs_.size()) != n) pairs_.resize(static_cast<size_t>(n));
  const UniformBspline b(q, ts);
  // Control points whose spans hold a blocked sample of the curve.
  std::vector<char> flagged(static_cast<size_t>(n), 0);
  const double step = map_.config().resolution_m / 2;
  const double speed = std::max(b.max_axis_velocity() * std::sqrt(3.0), 1e-3);
  const int samples = std::max(2, static_cast<int>(std::ceil(b.duration() * speed / step)));
  for (int k = 0; k <= samples; ++k) {
    const double t = b.duration() * k / samples;
    if (!map_.blocked(b.position(t))) continue;
    const int span = std::min(static_cast<int>(t / ts), n - 4);
    for (int i = span + 1; i <= span + 2; ++i) flagged[static_cast<size_t>(std::clamp(i, kOrder, n - kOrder - 1))] = 1;
  }
  const double res = map_.config().resolution_m;
  int stretches = 0;
  for (int i = kOrder; i < n - kOrder; ++i) {
    if (!flagged[static_cast<size_t>(i)]) continue;
    int in = i, out = i;
    while (out + 1 < n - kOrder && flagged[static_cast<size_t>(out + 1)]) ++out;
    i = out;
    ++stretches;
    // A* between the nearest unblocked control points around the stretch.
    int a = in - 1, z = out + 1;
    while (a > 0 && map_.blocked(q[a])) --a;
    while (z < n - 1 && map_.blocked(q[z])) ++z;
    if (map_.blocked(q[a]) || map_.blocked(q[z])) return -1;
    const auto path = grid_astar(map_, map_.cell_of(q[a]), map_.cell_of(q[z]), options_.search);
    if (!path) return -1;
    std::vector<Vec3> pts;
    for (const mapping::Cell& c : *path) pts.push_back(map_.centre_of(c));
    for (int j = in; j <= out; ++j) {
      // Where the plane through q_j across the curve meets the path.
      const Vec3 normal = q[j + 1] - q[j - 1];
      if (normal.norm() < 1e-9) continue;
      std::optional<Vec3> s;
      for (size_t k = 0; k + 1 < pts.size() && !s; ++k) {
        const double d0 = normal.dot(pts[k] - q[j]), d1 = normal.dot(pts[k + 1] - q[j]);
        if (d0 == 0) s = pts[k];
        else if ((d0 < 0) != (d1 < 0)) s = pts[k] + (pts[k + 1] - pts[k]) * (d0 / (d0 - d1));
      }
      if (!s) continue;
      const Vec3 to = *s - q[j];
      if (to.norm() < 1e-6) continue;
      const Vec3 v = to.normalized();
      // The obstacle's surface, stepping from s towards q_j and on beyond it.
      std::optional<Vec3> p;
      const double reach = to.norm() + 2.0;
      for (double d = 0; d <= reach && !p; d += res / 2)
        if (const Vec3 x = *s - d * v; map_.blocked(x)) p = x;
      if (!p) continue;
      auto& list = pairs_[static_cast<size_t>(j)];
      if (list.size() < 8) list.push_back({*p, v});
    }
  }
  return stretches;
}

namespace {

struct Problem {
  EgoOptimizer* optimizer;
  std::vector<Vec3> q;  // all control points; x holds the free ones
  double ts;
  int iterations = 0;   // of the current run
};

lbfgsfloatval_t evaluate(void* instance, const lbfgsfloatval_t* x, lbfgsfloatval_t* g, const int n, const lbfgsfloatval_t) {
  Problem& pr = *static_cast<Problem*>(instance);
  for (int k = 0; k < n / 3; ++k) pr.q[static_cast<size_t>(k + kOrder)] = Vec3(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
  std::vector<Vec3> grad;
  const double f = pr.optimizer->cost(pr.q, pr.ts, &grad);
  for (int k = 0; k < n / 3; ++k)
    for (int a = 0; a < 3; ++a) g[3 * k + a] = grad[static_cast<size_t>(k + kOrder)](a);
  return f;
}

int count_iterations(void* instance, const lbfgsfloatval_t*, const lbfgsfloatval_t*, const lbfgsfloatval_t,
                     const lbfgsfloatval_t, const lbfgsfloatval_t, const lbfgsfloatval_t, int, int k, int) {
  static_cast<Problem*>(instance)->iterations = k;
  return 0;
}

}  // namespace

OptimiseResult EgoOptimizer::optimise(const UniformBspline& initial) {
  OptimiseResult r;
  const int n = static_cast<int>(initial.control_points().size());
  if (n < 2 * kOrder + 1) throw error("ego optimiser: needs at least 7 control points, got ", n);
  pairs_.assign(static_cast<size_t>(n), {});
  Problem pr{this, initial.control_points(), initial.knot_span()};
  const int vars = 3 * (n - 2 * kOrder);
  std::vector<lbfgsfloatval_t> x(static_cast<size_t>(vars));
  lbfgs_parameter_t param;
  lbfgs_parameter_init(&param);
  param.m = options_.lbfgs_memory;
  param.max_iterations = options_.lbfgs_iterations;
  param.epsilon = 1e-5;
  param.linesearch = LBFGS_LINESEARCH_MORETHUENTE;
  for (int round = 0; round <= options_.max_rebounds; ++round) {
    const auto ts0 = std::chrono::steady_clock::now();
    const int stretches = add_pairs(pr.q, pr.ts);
    r.search_ms += ms_since(ts0);
    if (stretches < 0) {
      r.spline = UniformBspline(pr.q, pr.ts);
      r.why = "no way around an obstacle (A* failed)";
      return r;
    }
    if (round > 0 && stretches == 0) break;  // the last optimisation left no collision
    const auto to0 = std::chrono::steady_clock::now();
    for (int k = 0; k < n - 2 * kOrder; ++k)
      for (int a = 0; a < 3; ++a) x[static_cast<size_t>(3 * k + a)] = pr.q[static_cast<size_t>(k + kOrder)](a);
    lbfgsfloatval_t fx = 0;
    pr.iterations = 0;
    // Every outcome (converged, the iteration limit, a line search that found no decrease) leaves
    // the best point so far in x, and it is used.
    lbfgs(vars, x.data(), &fx, evaluate, count_iterations, &pr, &param);
    r.iterations += pr.iterations;
    for (int k = 0; k < n - 2 * kOrder; ++k)
      pr.q[static_cast<size_t>(k + kOrder)] = Vec3(x[static_cast<size_t>(3 * k)], x[static_cast<size_t>(3 * k + 1)],
                                                   x[static_cast<size_t>(3 * k + 2)]);
    r.optimise_ms += ms_since(to0);
    r.rebounds = round;
  }
  UniformBspline b(pr.q, pr.ts);
  // Refine: stretch the time where the limits are exceeded by more than 5%, keeping the start
  // state and fitting the old path (at most 3 passes).
  const Vec3 v0 = initial.velocity(0), a0 = initial.acceleration(0);
  for (int pass = 0; pass < 3; ++pass) {
    const double v = b.max_axis_velocity() / options_.max_vel_mps, a = b.max_axis_acceleration() / options_.max_acc_mps2;
    if (v <= 1.05 && a <= 1.05) break;
    b = b.stretched(std::max(v, std::sqrt(a)), v0, a0);
  }
  r.spline = b;
  if (collides(b)) {
    r.why = "still in collision after " + std::to_string(r.rebounds) + " rebounds";
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace saga::plan
