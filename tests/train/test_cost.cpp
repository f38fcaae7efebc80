#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/quintic.hpp"
#include "saga/core/random.hpp"
#include "saga/train/cost.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "train/cost_fixture.hpp"

namespace saga::train {
namespace {

using testing::Fixture;

double smooth_l1(double x, double y) {
  const double d = std::abs(x - y);
  return d < 1.0 ? 0.5 * d * d : d - 0.5;
}

TEST(Cost, BatchedCostEqualsDoublePrecisionCoreComputation) {
  const Fixture f(6);
  const LatticeConfig lc;
  const MotionLimits lim;
  CostWeights w;
  w.goal_lateral = 0.0;  // without the lateral goal part first; YOPO's default below, and a ceiling
  const AnchorLattice lattice(lc);
  const EsdfBank bank(f.grids);
  const CostTerms c = trajectory_cost(decode_batch(f.u, lc, lim), f.inputs(), bank, lc, lim, w);
  const double T = horizon_s(lc, lim);
  CostWeights w_barrier = w;
  w_barrier.barrier = 10.0;
  w_barrier.barrier_m = 1.5;
  const CostTerms cb = trajectory_cost(decode_batch(f.u, lc, lim), f.inputs(), bank, lc, lim, w_barrier);
  const CostWeights w_lateral;  // the default: YOPO's lateral part, w_l = 0.5
  ASSERT_EQ(w_lateral.goal_lateral, 0.5);
  const CostTerms cl = trajectory_cost(decode_batch(f.u, lc, lim), f.inputs(), bank, lc, lim, w_lateral);
  double lateral_sum = 0;
  int charged = 0;
  for (int b = 0; b < 6; ++b) {
    CostWeights wb = w;
    wb.ceiling_m = f.poses[b].position.z() + 1.0;  // one ceiling per sample: run the batch for this one
    const CostTerms cc = trajectory_cost(decode_batch(f.u, lc, lim), f.inputs(), bank, lc, lim, wb);
    for (int n = 0; n < 15; ++n) {
      AnchorOutput un;
      for (int k = 0; k < 9; ++k) un(k) = f.u[b][n][k].item<double>();
      State start;
      start.velocity = f.v0[b];
      start.acceleration = f.a0[b];
      const State end = decode_anchor(lattice.anchor(n), un, lc, lim);
      const Quintic q(start, end, T);
      double safety = 0;
      const Mat3 R = world_from_body(f.poses[b]);
      for (int k = 1; k <= w.safety_samples; ++k) {
        const double d = f.grids[f.map[b]].sample(R * q.position(T * k / w.safety_samples) + f.poses[b].position).distance;
        safety += std::exp(-(d - w.safety_d0_m) / w.safety_sigma_m) / w.safety_samples;
      }
      const double goal = smooth_l1(end.position.dot(f.goal[b].normalized()), f.goal[b].norm());
      const double J = w.smoothness * q.jerk_integral() + w.acceleration * q.acceleration_integral() +
                       w.safety * safety + w.goal * goal;
      EXPECT_NEAR(c.smoothness[b][n].item<double>(), q.jerk_integral(), 1e-5 * (1 + q.jerk_integral()));
      EXPECT_NEAR(c.acceleration[b][n].item<double>(), q.acceleration_integral(), 1e-5 * (1 + q.acceleration_integral()));
      EXPECT_NEAR(c.safety[b][n].item<double>(), safety, 1e-5 * (1 + safety));
      EXPECT_NEAR(c.goal[b][n].item<double>(), goal, 1e-5 * (1 + goal));
      EXPECT_NEAR(c.total[b][n].item<double>(), J, 1e-5 * (1 + J));
      // The core (double precision, one candidate) cost is the same J.
      const auto grid = [&](const Vec3& x) { return f.grids[f.map[b]].sample(x).distance; };
      EXPECT_NEAR(saga::trajectory_cost(q, f.goal[b], R, f.poses[b].position, w, grid).total, J, 1e-9 * (1 + J));
      // With a virtual ceiling the batched and the core costs still agree.
      CostWeights wc = w;
      wc.ceiling_m = f.poses[b].position.z() + 1.0;
      const double Jc = saga::trajectory_cost(q, f.goal[b], R, f.poses[b].position, wc, grid).total;
      EXPECT_NEAR(cc.total[b][n].item<double>(), Jc, 1e-5 * (1 + Jc));
      // And with the barrier on the closest sample.
      const auto core_barrier = saga::trajectory_cost(q, f.goal[b], R, f.poses[b].position, w_barrier, grid);
      EXPECT_NEAR(cb.barrier[b][n].item<double>(), core_barrier.barrier, 1e-5);
      EXPECT_NEAR(cb.total[b][n].item<double>(), core_barrier.total, 1e-5 * (1 + core_barrier.total));
      // And with the lateral goal term.
      const auto core_lateral = saga::trajectory_cost(q, f.goal[b], R, f.poses[b].position, w_lateral, grid);
      EXPECT_NEAR(cl.goal_lateral[b][n].item<double>(), core_lateral.goal_lateral, 1e-5 * (1 + core_lateral.goal_lateral));
      EXPECT_NEAR(cl.total[b][n].item<double>(), core_lateral.total, 1e-5 * (1 + core_lateral.total));
      lateral_sum += core_lateral.goal_lateral;
      charged += core_barrier.barrier > 0.0;
    }
  }
  EXPECT_GT(charged, 5);  // the barrier was exercised
  EXPECT_GT(lateral_sum, 1.0);  // and the lateral term
}

TEST(Cost, GradientEqualsFiniteDifferences) {
  const Fixture f(3);
  const LatticeConfig lc;
  const MotionLimits lim;
  const CostWeights w;
  const EsdfBank bank(f.grids);
  const CostInputs in = f.inputs();
  auto u = f.u.clone().requires_grad_(true);
  auto loss_of = [&](const torch::Tensor& x) {
    return trajectory_cost(decode_batch(x, lc, lim), in, bank, lc, lim, w).total.sum();
  };
  loss_of(u).backward();
  const auto grad = u.grad();
  Rng rng(4);
  int checked = 0, agree = 0;
  for (int t = 0; t < 60; ++t) {
    const int b = static_cast<int>(rng.below(3)), n = static_cast<int>(rng.below(15)), k = static_cast<int>(rng.below(9));
    const double h = 1e-6;
    auto up = f.u.clone(), dn = f.u.clone();
    up[b][n][k] += h;
    dn[b][n][k] -= h;
    torch::NoGradGuard ng;
    const double fd = (loss_of(up).item<double>() - loss_of(dn).item<double>()) / (2 * h);
    const double g = grad[b][n][k].item<double>();
    ++checked;
    // Trilinear interpolation has kinks on cell faces: a central difference straddling one may
    // differ, so require agreement almost everywhere rather than everywhere.
    agree += std::abs(fd - g) <= 1e-4 * (1 + std::abs(fd));
  }
  EXPECT_GE(agree, checked - 2) << agree << " of " << checked;
}

TEST(Cost, EsdfBankMatchesGridSampling) {
  const Fixture f(1);
  const EsdfBank bank(f.grids);
  Rng rng(5);
  auto pts = torch::empty({2, 200, 3}, torch::kFloat64);
  for (int b = 0; b < 2; ++b)
    for (int m = 0; m < 200; ++m)
      for (int k = 0; k < 3; ++k) pts[b][m][k] = k < 2 ? rng.uniform(-13, 13) : rng.uniform(-1, 7);  // some outside
  const auto d = bank.sample(pts, torch::tensor({0, 1}, torch::kInt64));
  for (int b = 0; b < 2; ++b)
    for (int m = 0; m < 200; ++m) {
      const Vec3 p(pts[b][m][0].item<double>(), pts[b][m][1].item<double>(), pts[b][m][2].item<double>());
      EXPECT_NEAR(d[b][m].item<double>(), f.grids[b].sample(p).distance, 1e-5);
    }
}

// The fused lookup (one loop, its gradient beside the value) against the reference made of
// LibTorch operations, in both precisions, on points inside and outside the grids.
TEST(Cost, FusedEsdfSampleEqualsTheReferenceInValueAndGradient) {
  const Fixture f(1);
  const EsdfBank bank(f.grids);
  for (const auto type : {torch::kFloat64, torch::kFloat32}) {
    torch::manual_seed(7);
    auto base = torch::rand({3, 300, 3}, torch::kFloat64) * torch::tensor({26.0, 26.0, 8.0}, torch::kFloat64) -
                torch::tensor({13.0, 13.0, 1.0}, torch::kFloat64);
    base = base.to(type);
    const auto index = torch::tensor({0, 1, 1}, torch::kInt64);
    const auto weights = torch::rand({3, 300}, torch::kFloat64).to(type);
    auto a = base.clone().requires_grad_(true), b = base.clone().requires_grad_(true);
    const auto da = bank.sample(a, index), db = bank.sample_reference(b, index);
    (da * weights).sum().backward();
    (db * weights).sum().backward();
    const double tol = type == torch::kFloat64 ? 1e-12 : 2e-5;
    EXPECT_LT((da - db).abs().max().item<double>(), tol);
    EXPECT_LT((a.grad() - b.grad()).abs().max().item<double>(), 100 * tol);
    EXPECT_GT(a.grad().abs().sum().item<double>(), 1.0);
    EXPECT_EQ(da.scalar_type(), type);
  }
  EXPECT_THROW(bank.sample(torch::zeros({2, 5, 3}), torch::tensor({0, 2}, torch::kInt64)), Error);
  EXPECT_THROW(bank.sample(torch::zeros({2, 5}), torch::tensor({0, 1}, torch::kInt64)), Error);
}

}  // namespace
}  // namespace saga::train
