#include "saga/plan/classical/fast_optimizer.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"

namespace saga::plan {

namespace {
constexpr int kFixed = 3;  // the start state's control points
}

FastOptimizer::FastOptimizer(const FastOptions& options, const mapping::LocalEsdf& esdf) : options_(options), esdf_(esdf) {
  options_.validate();
}

double FastOptimizer::cost(const std::vector<Vec3>& q, double ts, const Vec3& end, std::vector<Vec3>* gradient) const {
  const int n = static_cast<int>(q.size());
  std::vector<Vec3> g(q.size(), Vec3::Zero());
  double smooth = 0, dist = 0, feas = 0;
  std::vector<Vec3> gs(q.size(), Vec3::Zero()), gd(q.size(), Vec3::Zero()), gf(q.size(), Vec3::Zero());
  for (int i = 0; i + 3 < n; ++i) {
    const Vec3 j = q[i + 3] - 3 * q[i + 2] + 3 * q[i + 1] - q[i];
    smooth += j.squaredNorm();
    gs[i + 3] += 2 * j, gs[i + 2] -= 6 * j, gs[i + 1] += 6 * j, gs[i] -= 2 * j;
  }
  for (int i = kFixed; i < n; ++i) {
    Vec3 grad;
    const double d = esdf_.distance(q[i], &grad);
    if (d < options_.dist0_m) {
      dist += (d - options_.dist0_m) * (d - options_.dist0_m);
      gd[i] += 2 * (d - options_.dist0_m) * grad;
    }
  }
  const double vm2 = options_.max_vel_mps * options_.max_vel_mps, am2 = options_.max_acc_mps2 * options_.max_acc_mps2;
  for (int i = 0; i + 1 < n; ++i) {
    const Vec3 v = (q[i + 1] - q[i]) / ts;
    for (int k = 0; k < 3; ++k) {
      const double e = v(k) * v(k) - vm2;
      if (e <= 0) continue;
      feas += e * e;
      const double d = 4 * e * v(k) / ts;  // d(e^2)/dv * dv/dq
      gf[i + 1](k) += d, gf[i](k) -= d;
    }
  }
  for (int i = 0; i + 2 < n; ++i) {
    const Vec3 a = (q[i + 2] - 2 * q[i + 1] + q[i]) / (ts * ts);
    for (int k = 0; k < 3; ++k) {
      const double e = a(k) * a(k) - am2;
      if (e <= 0) continue;
      feas += e * e;
      const double d = 4 * e * a(k) / (ts * ts);
      gf[i + 2](k) += d, gf[i + 1](k) -= 2 * d, gf[i](k) += d;
    }
  }
  const Vec3 p_end = (q[n - 3] + 4 * q[n - 2] + q[n - 1]) / 6;
  const double endc = (p_end - end).squaredNorm();
  const Vec3 ge = 2 * (p_end - end) / 6;
  if (gradient) {
    gradient->assign(q.size(), Vec3::Zero());
    for (int i = kFixed; i < n; ++i)
      (*gradient)[i] = options_.lambda_smooth * gs[i] + options_.lambda_dist * gd[i] + options_.lambda_feas * gf[i];
    (*gradient)[n - 3] += options_.lambda_end * ge;
    (*gradient)[n - 2] += options_.lambda_end * 4 * ge;
    (*gradient)[n - 1] += options_.lambda_end * ge;
  }
  return options_.lambda_smooth * smooth + options_.lambda_dist * dist + options_.lambda_feas * feas +
         options_.lambda_end * endc;
}

UniformBspline FastOptimizer::reallocate(const UniformBspline& input) const {
  UniformBspline b = input;
  const Vec3 v0 = input.velocity(0), a0 = input.acceleration(0);
  for (int pass = 0; pass < options_.realloc_passes; ++pass) {
    const double v = b.max_axis_velocity() / options_.max_vel_mps, a = b.max_axis_acceleration() / options_.max_acc_mps2;
    if (v <= 1.0 + 1e-9 && a <= 1.0 + 1e-9) break;
    b = b.stretched(std::min(options_.realloc_max_ratio, std::max(v, std::sqrt(a))), v0, a0);
  }
  return b;
}

namespace {
struct Problem {
  const FastOptimizer* optimizer;
  std::vector<Vec3> q;
  double ts;
  Vec3 end;
  int evaluations = 0;
};

double objective(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  Problem& pr = *static_cast<Problem*>(data);
  for (size_t k = 0; k < x.size() / 3; ++k) pr.q[k + kFixed] = Vec3(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
  std::vector<Vec3> g;
  const double f = pr.optimizer->cost(pr.q, pr.ts, pr.end, grad.empty() ? nullptr : &g);
  if (!grad.empty())
    for (size_t k = 0; k < x.size() / 3; ++k)
      for (int a = 0; a < 3; ++a) grad[3 * k + static_cast<size_t>(a)] = g[k + kFixed](a);
  ++pr.evaluations;
  return f;
}
}  // namespace

UniformBspline FastOptimizer::optimise(const UniformBspline& initial, int* evaluations) const {
  const int n = static_cast<int>(initial.control_points().size());
  if (n < kFixed + 2) throw error("fast optimiser: needs at least 5 control points, got ", n);
  Problem pr{this, initial.control_points(), initial.knot_span(), initial.position(initial.duration())};
  const unsigned vars = static_cast<unsigned>(3 * (n - kFixed));
  std::vector<double> x(vars);
  for (int k = 0; k < n - kFixed; ++k)
    for (int a = 0; a < 3; ++a) x[static_cast<size_t>(3 * k + a)] = pr.q[static_cast<size_t>(k + kFixed)](a);
  nlopt::opt opt(nlopt::LD_LBFGS, vars);
  opt.set_min_objective(objective, &pr);
  opt.set_maxeval(options_.max_evaluations);
  if (options_.max_time_s > 0) opt.set_maxtime(options_.max_time_s);
  opt.set_xtol_rel(1e-5);
  double f = 0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {
    // NLopt's roundoff and forced stops leave the best point so far in x: it is used.
  }
  for (int k = 0; k < n - kFixed; ++k)
    pr.q[static_cast<size_t>(k + kFixed)] = Vec3(x[static_cast<size_t>(3 * k)], x[static_cast<size_t>(3 * k + 1)],
                                                 x[static_cast<size_t>(3 * k + 2)]);
  if (evaluations) *evaluations = pr.evaluations;
  return reallocate(UniformBspline(pr.q, pr.ts));
}

}  // namespace saga::plan
