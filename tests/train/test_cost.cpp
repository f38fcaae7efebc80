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

namespace saga::train {
namespace {

struct Fixture {
  std::vector<world::EsdfGrid> grids;
  std::vector<Pose> poses;
  std::vector<Vec3> v0, a0, goal;
  std::vector<int> map;
  torch::Tensor u;  // [B, 15, 9] double

  explicit Fixture(int B) {
    for (std::uint64_t seed : {1, 2}) {
      world::PillarsConfig pc;
      pc.x_min = -10, pc.x_max = 10, pc.y_min = -10, pc.y_max = 10, pc.start_x = -8, pc.goal_x = 8;
      pc.start_goal_y_range = 2;
      world::EsdfConfig ec;
      ec.resolution_m = 0.2;
      grids.push_back(world::EsdfGrid::build(world::GeometricWorld(world::generate_pillars(pc, seed)), ec));
    }
    Rng rng(3);
    for (int b = 0; b < B; ++b) {
      Pose p;
      p.position = Vec3(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(1, 3));
      p.yaw_rad = rng.uniform(-3, 3);
      p.pitch_rad = rng.normal(0, 0.15);
      p.roll_rad = rng.normal(0, 0.15);
      poses.push_back(p);
      v0.push_back(Vec3(rng.uniform(0, 5), rng.uniform(-1, 1), rng.uniform(-1, 1)));
      a0.push_back(Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1)));
      goal.push_back(Vec3(rng.uniform(2, 12), rng.uniform(-4, 4), rng.uniform(-1, 1)));
      map.push_back(b % 2);
    }
    u = torch::rand({B, 15, 9}, torch::kFloat64) * 1.8 - 0.9;
  }

  CostInputs inputs() const {
    const int B = static_cast<int>(poses.size());
    CostInputs in;
    in.velocity = torch::empty({B, 3}, torch::kFloat64);
    in.acceleration = torch::empty({B, 3}, torch::kFloat64);
    in.goal = torch::empty({B, 3}, torch::kFloat64);
    in.position = torch::empty({B, 3}, torch::kFloat64);
    in.R_wb = torch::empty({B, 3, 3}, torch::kFloat64);
    in.map_index = torch::empty({B}, torch::kInt64);
    for (int b = 0; b < B; ++b) {
      const Mat3 R = world_from_body(poses[b]);
      for (int j = 0; j < 3; ++j) {
        in.velocity[b][j] = v0[b](j);
        in.acceleration[b][j] = a0[b](j);
        in.goal[b][j] = goal[b](j);
        in.position[b][j] = poses[b].position(j);
        for (int i = 0; i < 3; ++i) in.R_wb[b][j][i] = R(j, i);
      }
      in.map_index[b] = map[b];
    }
    return in;
  }
};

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

TEST(Cost, LossCombinesTrajectoryAndScoreTerms) {
  const Fixture f(4);
  const EsdfBank bank(f.grids);
  const CostWeights w;
  const auto score = torch::rand({4, 15}, torch::kFloat64);
  const LossTerms l = planner_loss(f.u, score, f.inputs(), bank, {}, {}, w);
  const CostTerms c = trajectory_cost(decode_batch(f.u, {}, {}), f.inputs(), bank, {}, {}, w);
  EXPECT_NEAR(l.traj.item<double>(), c.total.mean().item<double>(), 1e-12);
  const double s = torch::nn::functional::smooth_l1_loss(score, c.total).item<double>();
  EXPECT_NEAR(l.score.item<double>(), s, 1e-12);
  EXPECT_NEAR(l.loss.item<double>(), l.traj.item<double>() + s, 1e-12);
}

TEST(Cost, RankingLossIsTheListwiseCrossEntropyAndAgreesWithTheRegression) {
  const Fixture f(4);
  const EsdfBank bank(f.grids);
  CostWeights w;
  EXPECT_EQ(w.score_ranking, 0.0);  // off by default: the paper's score loss alone
  const auto score = torch::rand({4, 15}, torch::kFloat64);
  EXPECT_EQ(planner_loss(f.u, score, f.inputs(), bank, {}, {}, w).ranking.item<double>(), 0.0);
  w.score_ranking = 0.7;
  w.ranking_temperature = 0.3;
  const LossTerms l = planner_loss(f.u, score, f.inputs(), bank, {}, {}, w);
  const CostTerms c = trajectory_cost(decode_batch(f.u, {}, {}), f.inputs(), bank, {}, {}, w);
  double ce = 0;
  for (int b = 0; b < 4; ++b) {
    double zp = 0, zq = 0;
    for (int n = 0; n < 15; ++n) {
      zp += std::exp(-c.total[b][n].item<double>() / 0.3);
      zq += std::exp(-score[b][n].item<double>() / 0.3);
    }
    for (int n = 0; n < 15; ++n)
      ce -= std::exp(-c.total[b][n].item<double>() / 0.3) / zp * (-score[b][n].item<double>() / 0.3 - std::log(zq));
  }
  EXPECT_NEAR(l.ranking.item<double>(), ce / 4, 1e-9);
  const double smooth = torch::nn::functional::smooth_l1_loss(score, c.total).item<double>();
  EXPECT_NEAR(l.loss.item<double>(), c.total.mean().item<double>() + smooth + 0.7 * ce / 4, 1e-9);
  // At score = J its gradient in the score vanishes, as the regression's does.
  auto exact = c.total.detach().clone().requires_grad_(true);
  planner_loss(f.u, exact, f.inputs(), bank, {}, {}, w).ranking.backward();
  EXPECT_LT(exact.grad().abs().max().item<double>(), 1e-12);
  EXPECT_THROW(read_cost_weights(Config::from_string("cost: {ranking_temperature: 0}", "t")), Error);
  EXPECT_THROW(read_cost_weights(Config::from_string("cost: {score_ranking: -1}", "t")), Error);
}

TEST(Cost, CollisionFirstTargetIsTheBestSafeCandidateByBruteForce) {
  torch::manual_seed(11);
  for (int trial = 0; trial < 50; ++trial) {
    const int B = 6, N = 15;
    const auto cost = torch::rand({B, N}, torch::kFloat64) * (trial % 3 == 0 ? 20.0 : 2.0);
    auto clearance = torch::rand({B, N}, torch::kFloat64) * 0.6;
    if (trial % 5 == 0) clearance.select(0, 0).fill_(0.1);  // a sample where every candidate collides
    const double collision_m = 0.25;
    const auto target = collision_first_target(cost, clearance, collision_m);
    for (int b = 0; b < B; ++b) {
      int best_safe = -1, best = 0;
      for (int n = 0; n < N; ++n) {
        if (cost[b][n].item<double>() < cost[b][best].item<double>()) best = n;
        if (clearance[b][n].item<double>() > collision_m &&
            (best_safe < 0 || cost[b][n].item<double>() < cost[b][best_safe].item<double>()))
          best_safe = n;
      }
      EXPECT_EQ(target[b].item<std::int64_t>(), best_safe >= 0 ? best_safe : best) << "trial " << trial << " sample " << b;
    }
    // The loss: the mean over samples of -log softmax(-score)[target].
    const auto score = torch::rand({B, N}, torch::kFloat64) * 3.0;
    double ce = 0;
    for (int b = 0; b < B; ++b) {
      double z = 0;
      for (int n = 0; n < N; ++n) z += std::exp(-score[b][n].item<double>());
      ce += score[b][target[b].item<std::int64_t>()].item<double>() + std::log(z);
    }
    EXPECT_NEAR(collision_first_loss(score, cost, clearance, collision_m).item<double>(), ce / B, 1e-12);
  }
  EXPECT_THROW(collision_first_loss(torch::rand({2, 15}), torch::rand({2, 15}), torch::rand({2, 14}), 0.25), Error);
}

TEST(Cost, ScoreObjectivesChooseTheScoreTerm) {
  const Fixture f(4);
  const EsdfBank bank(f.grids);
  CostWeights w;
  EXPECT_EQ(w.score_objective, "regression");  // the paper's by default
  const auto score = torch::rand({4, 15}, torch::kFloat64);
  const CostTerms c = trajectory_cost(decode_batch(f.u, {}, {}), f.inputs(), bank, {}, {}, w);
  const double smooth = torch::nn::functional::smooth_l1_loss(score, c.total).item<double>();
  const auto clearance = candidate_clearance(f.u, f.inputs(), bank, {}, {});
  const double ce = collision_first_loss(score, c.total, clearance, w.score_collision_m).item<double>();
  EXPECT_NEAR(planner_loss(f.u, score, f.inputs(), bank, {}, {}, w).score.item<double>(), smooth, 1e-12);
  w.score_objective = "collision_first";
  w.score = 2.0;
  const LossTerms first = planner_loss(f.u, score, f.inputs(), bank, {}, {}, w);
  EXPECT_NEAR(first.score.item<double>(), ce, 1e-12);
  EXPECT_NEAR(first.loss.item<double>(), c.total.mean().item<double>() + 2.0 * ce, 1e-9);
  w.score_objective = "both";
  EXPECT_NEAR(planner_loss(f.u, score, f.inputs(), bank, {}, {}, w).score.item<double>(), ce + smooth, 1e-12);
  // The score is what the cross-entropy moves: its gradient reaches it.
  auto s = score.clone().requires_grad_(true);
  w.score_objective = "collision_first";
  planner_loss(f.u, s, f.inputs(), bank, {}, {}, w).loss.backward();
  EXPECT_GT(s.grad().abs().sum().item<double>(), 0.0);
  EXPECT_THROW(read_cost_weights(Config::from_string("cost: {score_objective: top1}", "t")), Error);
  EXPECT_THROW(read_cost_weights(Config::from_string("cost: {score_collision_m: -0.1}", "t")), Error);
  EXPECT_EQ(read_cost_weights(Config::from_string("cost: {score_objective: both}", "t")).score_objective, "both");
}

TEST(Cost, RankingCountsAgreeWithBruteForce) {
  Rng rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    const int B = 1 + static_cast<int>(rng.below(12)), N = 15;
    auto score = torch::rand({B, N}, torch::kFloat64), cost = torch::rand({B, N}, torch::kFloat64) * 3;
    if (trial % 4 == 0) cost = score * 2 + 1;  // a perfect ranking
    const RankingCounts r = ranking_counts(score, cost);
    std::int64_t top1 = 0, top3 = 0;
    double regret = 0;
    for (int b = 0; b < B; ++b) {
      int choice = 0;
      for (int n = 1; n < N; ++n)
        if (score[b][n].item<double>() < score[b][choice].item<double>()) choice = n;
      const double Jc = cost[b][choice].item<double>();
      int below = 0;
      double best = Jc;
      for (int n = 0; n < N; ++n) {
        below += cost[b][n].item<double>() < Jc;
        best = std::min(best, cost[b][n].item<double>());
      }
      top1 += below == 0;
      top3 += below < 3;
      regret += Jc - best;
    }
    EXPECT_EQ(r.samples, B);
    EXPECT_EQ(r.top1, top1);
    EXPECT_EQ(r.top3, top3);
    EXPECT_NEAR(r.regret_sum, regret, 1e-12);
    if (trial % 4 == 0) {
      EXPECT_EQ(r.top1, B);
      EXPECT_NEAR(r.mean_regret(), 0.0, 1e-15);
    }
  }
  EXPECT_THROW(ranking_counts(torch::rand({2, 15}), torch::rand({2, 14})), Error);
}

// The clearance of every candidate against the double-precision quintic sampled on the grid, and
// the safe- and collision-choice counts against counting by hand, on seeded cases where some
// candidates pass through pillars.
TEST(Cost, ClearanceAndSafeChoiceAgreeWithBruteForce) {
  const Fixture f(8);
  const LatticeConfig lc;
  const MotionLimits lim;
  const AnchorLattice lattice(lc);
  const EsdfBank bank(f.grids);
  const int K = 60;
  const torch::Tensor clearance = candidate_clearance(f.u, f.inputs(), bank, lc, lim, K);
  ASSERT_EQ(clearance.sizes(), (std::vector<int64_t>{8, 15}));
  const double T = horizon_s(lc, lim);
  std::vector<std::vector<double>> truth(8, std::vector<double>(15));
  int unsafe = 0;
  for (int b = 0; b < 8; ++b) {
    const Mat3 R = world_from_body(f.poses[b]);
    for (int n = 0; n < 15; ++n) {
      AnchorOutput un;
      for (int k = 0; k < 9; ++k) un(k) = f.u[b][n][k].item<double>();
      State start;
      start.velocity = f.v0[b];
      start.acceleration = f.a0[b];
      const Quintic q(start, decode_anchor(lattice.anchor(n), un, lc, lim), T);
      double d = std::numeric_limits<double>::infinity();
      for (int k = 0; k <= K; ++k)
        d = std::min(d, f.grids[f.map[b]].sample(R * q.position(T * k / K) + f.poses[b].position).distance);
      truth[b][n] = d;
      EXPECT_NEAR(clearance[b][n].item<double>(), d, 1e-6) << b << " " << n;
      unsafe += d <= 0.25;
    }
  }
  ASSERT_GT(unsafe, 3) << "the case exercises unsafe candidates";
  Rng rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    const auto score = torch::rand({8, 15}, torch::kFloat64), cost = torch::rand({8, 15}, torch::kFloat64);
    const double collision_m = rng.uniform(0.1, 1.5);  // from few unsafe candidates to most
    const RankingCounts r = ranking_counts(score, cost, clearance, collision_m);
    std::int64_t available = 0, safe_choice = 0, best_unsafe = 0;
    for (int b = 0; b < 8; ++b) {
      int choice = 0, best = 0;
      bool any = false;
      for (int n = 0; n < 15; ++n) {
        if (score[b][n].item<double>() < score[b][choice].item<double>()) choice = n;
        if (cost[b][n].item<double>() < cost[b][best].item<double>()) best = n;
        any = any || clearance[b][n].item<double>() > collision_m;
      }
      if (!any) continue;
      ++available;
      safe_choice += clearance[b][choice].item<double>() > collision_m;
      best_unsafe += !(clearance[b][best].item<double>() > collision_m);
    }
    EXPECT_EQ(r.checked, 8);
    EXPECT_EQ(r.safe_available, available);
    EXPECT_EQ(r.safe_choice, safe_choice);
    EXPECT_EQ(r.collision_choice, available - safe_choice);
    EXPECT_EQ(r.best_j_unsafe, best_unsafe);
    if (available > 0) EXPECT_DOUBLE_EQ(r.safe_choice_rate(), static_cast<double>(safe_choice) / available);
    EXPECT_DOUBLE_EQ(r.collision_choice_rate(), static_cast<double>(available - safe_choice) / 8);
    EXPECT_DOUBLE_EQ(r.best_j_unsafe_rate(), static_cast<double>(best_unsafe) / 8);
  }
  // Choosing by the clearance itself never picks an unsafe candidate where a safe one exists.
  const RankingCounts by_clearance = ranking_counts(-clearance, clearance, clearance);
  EXPECT_EQ(by_clearance.collision_choice, 0);
  EXPECT_EQ(by_clearance.safe_choice, by_clearance.safe_available);
  // Without clearances no sample is checked; a clearance of another shape is refused.
  EXPECT_EQ(ranking_counts(clearance, clearance).checked, 0);
  EXPECT_THROW(ranking_counts(clearance, clearance, clearance.narrow(1, 0, 14)), Error);
}

}  // namespace
}  // namespace saga::train
