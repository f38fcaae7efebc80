// The score head's losses and the offline measures of its choice, against brute force.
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
