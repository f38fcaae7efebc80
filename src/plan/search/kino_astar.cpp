#include "saga/plan/search/kino_astar.hpp"

#include <unsupported/Eigen/Polynomials>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <unordered_map>

#include "saga/core/error.hpp"
#include "saga/plan/search/cell_key.hpp"

namespace saga::plan {

double double_integrator_cost(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1, double T, double w_time) {
  const Vec3 dp = p1 - p0;
  return 12 * dp.squaredNorm() / (T * T * T) - 12 * (v0 + v1).dot(dp) / (T * T) +
         4 * (v0.squaredNorm() + v0.dot(v1) + v1.squaredNorm()) / T + w_time * T;
}

double double_integrator_min_cost(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1, double w_time,
                                  double* best_T) {
  if (!(w_time > 0)) throw error("double integrator: w_time must be > 0, got ", w_time);
  const Vec3 dp = p1 - p0;
  const double c1 = -36 * dp.squaredNorm(), c2 = 24 * (v0 + v1).dot(dp),
               c3 = -4 * (v0.squaredNorm() + v0.dot(v1) + v1.squaredNorm());
  // dJ/dT = 0: w T^4 + c3 T^2 + c2 T + c1 = 0 (coefficients in increasing powers).
  Eigen::Matrix<double, 5, 1> coeffs;
  coeffs << c1, c2, c3, 0.0, w_time;
  Eigen::PolynomialSolver<double, 4> solver(coeffs);
  double best = std::numeric_limits<double>::infinity(), T_best = 1.0;
  for (const auto& r : solver.roots()) {
    if (std::abs(r.imag()) > 1e-8 * std::max(1.0, std::abs(r.real())) || !(r.real() > 1e-6)) continue;
    const double J = double_integrator_cost(p0, v0, p1, v1, r.real(), w_time);
    if (J < best) best = J, T_best = r.real();
  }
  if (!std::isfinite(best)) {  // at rest on the spot: only the time term, at T -> 0
    best = 0.0, T_best = 0.0;
  }
  if (best_T) *best_T = T_best;
  return best;
}

namespace {

struct Node {
  Vec3 p, v;
  double g = 0.0, t = 0.0;
  int parent = -1;
  Vec3 u = Vec3::Zero();  // the input held from the parent
  double tau = 0.0;       // for this long
  bool closed = false;
};

State integrate(const Vec3& p, const Vec3& v, const Vec3& u, double t) {
  State s;
  s.position = p + v * t + 0.5 * u * t * t;
  s.velocity = v + u * t;
  s.acceleration = u;
  return s;
}

// The optimal cubic from (p0, v0) to (p1, v1) in T, at t.
State shot_at(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1, double T, double t) {
  const Vec3 c2 = (3 * (p1 - p0) - (2 * v0 + v1) * T) / (T * T), c3 = (-2 * (p1 - p0) + (v0 + v1) * T) / (T * T * T);
  State s;
  s.position = p0 + v0 * t + c2 * t * t + c3 * t * t * t;
  s.velocity = v0 + 2 * c2 * t + 3 * c3 * t * t;
  s.acceleration = 2 * c2 + 6 * c3 * t;
  return s;
}

}  // namespace

std::optional<KinoPath> kino_astar(const mapping::OccupancyMap& map, const State& start, const Vec3& goal,
                                   const KinoSearchOptions& o, double sample_dt) {
  if (!start.position.allFinite() || !start.velocity.allFinite() || !start.acceleration.allFinite() || !goal.allFinite())
    throw error("kinodynamic A*: the start state and goal must be finite");
  if (!(sample_dt > 0)) throw error("kinodynamic A*: the sample spacing must be > 0 s");
  const double res = map.config().resolution_m;
  // A start inside the inflation (after a brake beside an obstacle) may move out of it: samples
  // that near the start are not checked then.
  const double free_radius = map.blocked(start.position) ? map.config().inflation_m + res : 0.0;
  const auto blocked = [&](const Vec3& p) {
    return !map.in_box(map.cell_of(p)) || (map.blocked(p) && (p - start.position).norm() >= free_radius);
  };
  const auto clear = [&](const Vec3& p0, const Vec3& v0, const Vec3& u, double tau) {
    const double length = (v0.norm() + 0.5 * u.norm() * tau) * tau;  // bounds the arc length
    const int n = std::max(2, static_cast<int>(std::ceil(length / (res / 2))));
    for (int k = 1; k <= n; ++k) {
      if (blocked(integrate(p0, v0, u, tau * k / n).position)) return false;
    }
    return true;
  };
  const auto h = [&](const Vec3& p, const Vec3& v) {
    return o.lambda_heu * double_integrator_min_cost(p, v, goal, Vec3::Zero(), o.w_time);
  };
  // The one-shot from a node to the goal at rest, within the limits and clear.
  const auto shot = [&](const Vec3& p, const Vec3& v, double* T_out) {
    double T = 0;
    double_integrator_min_cost(p, v, goal, Vec3::Zero(), o.w_time, &T);
    if (!(T > 1e-3)) return false;
    // Half a cell apart at the per-axis speed limit's largest speed.
    const int n = std::max(4, static_cast<int>(std::ceil(T * o.max_vel_mps * std::sqrt(3.0) / (res / 2))));
    for (int k = 0; k <= n; ++k) {
      const State s = shot_at(p, v, goal, Vec3::Zero(), T, T * k / n);
      if (s.velocity.cwiseAbs().maxCoeff() > o.max_vel_mps * 1.001 || s.acceleration.cwiseAbs().maxCoeff() > o.max_acc_mps2 * 1.001)
        return false;
      if (blocked(s.position)) return false;
    }
    *T_out = T;
    return true;
  };

  std::vector<Node> nodes;
  std::unordered_map<std::uint64_t, int> by_cell;
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  Node root;
  root.p = start.position;
  root.v = start.velocity;
  nodes.push_back(root);
  open.emplace(h(root.p, root.v), 0);
  std::vector<Vec3> inputs;
  const double a = o.max_acc_mps2;
  for (double ax : {-a, -a / 2, 0.0, a / 2, a})
    for (double ay : {-a, -a / 2, 0.0, a / 2, a})
      for (double az : {-a, -a / 2, 0.0, a / 2, a}) inputs.emplace_back(ax, ay, az);
  int expansions = 0, end = -1;
  double shot_T = 0;
  while (!open.empty() && end < 0) {
    const int i = open.top().second;
    open.pop();
    if (nodes[i].closed) continue;
    nodes[i].closed = true;
    const Vec3 p = nodes[i].p, v = nodes[i].v;
    if ((p - goal).norm() <= o.goal_tolerance_m && shot(p, v, &shot_T)) {
      end = i;
      break;
    }
    if ((p - start.position).norm() >= o.horizon_m) {
      end = i;
      shot_T = 0;
      break;
    }
    if (++expansions > o.max_expansions) return std::nullopt;
    const bool first = i == 0;
    std::vector<std::pair<Vec3, double>> moves;
    if (first) {
      for (int k = 1; k <= 20; ++k) moves.emplace_back(start.acceleration, o.init_max_tau_s * k / 20);
    }
    for (const Vec3& u : inputs) moves.emplace_back(u, o.tau_s);
    for (const auto& [u, tau] : moves) {
      const State next = integrate(p, v, u, tau);
      if (next.velocity.cwiseAbs().maxCoeff() > o.max_vel_mps) continue;
      const mapping::Cell cell = map.cell_of(next.position);
      if (cell == map.cell_of(p)) continue;  // the same cell: nothing gained
      const double g = nodes[i].g + (u.squaredNorm() + o.w_time) * tau;
      const std::uint64_t k = cell_key(cell);
      const auto it = by_cell.find(k);
      if (it != by_cell.end() && (nodes[it->second].closed || nodes[it->second].g <= g)) continue;
      if (!clear(p, v, u, tau)) continue;
      Node n;
      n.p = next.position, n.v = next.velocity, n.g = g, n.t = nodes[i].t + tau, n.parent = i, n.u = u, n.tau = tau;
      nodes.push_back(n);
      const int id = static_cast<int>(nodes.size()) - 1;
      by_cell[k] = id;
      open.emplace(g + h(n.p, n.v), id);
    }
  }
  if (end < 0) return std::nullopt;
  // The path: the primitives from the root, then the shot.
  std::vector<int> chain;
  for (int i = end; i > 0; i = nodes[i].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  KinoPath path;
  path.sample_dt = sample_dt;
  path.expansions = expansions;
  path.reached_goal = shot_T > 0;
  double total = 0;
  for (int i : chain) total += nodes[i].tau;
  const double T_all = total + shot_T;
  const int n = std::max(2, static_cast<int>(std::ceil(T_all / sample_dt)));
  path.sample_dt = T_all / n;
  for (int k = 0; k <= n; ++k) {
    double t = path.sample_dt * k;
    State s;
    bool found = false;
    for (int i : chain) {
      if (t <= nodes[i].tau + 1e-12) {
        const Node& parent = nodes[nodes[i].parent];
        s = integrate(parent.p, parent.v, nodes[i].u, t);
        found = true;
        break;
      }
      t -= nodes[i].tau;
    }
    if (!found) {
      const Node& last = nodes[chain.empty() ? 0 : chain.back()];
      s = shot_T > 0 ? shot_at(last.p, last.v, goal, Vec3::Zero(), shot_T, std::min(t, shot_T))
                     : integrate(last.p, last.v, Vec3::Zero(), 0.0);
    }
    path.samples.push_back(s);
  }
  return path;
}

}  // namespace saga::plan
