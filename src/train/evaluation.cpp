#include "evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "saga/core/random.hpp"

namespace saga::train::detail {

void Averages::add(const LossTerms& l, const torch::Tensor& predicted, int count, const torch::Tensor& clearance) {
  ranking += ranking_counts(predicted, l.cost, clearance);
  loss += l.loss.item<double>() * count;
  traj += l.traj.item<double>() * count;
  score += l.score.item<double>() * count;
  smooth += l.smoothness.item<double>() * count;
  safe += l.safety.item<double>() * count;
  goal += l.goal.item<double>() * count;
  acc += l.acceleration.item<double>() * count;
  n += count;
}

std::string Averages::csv() const {
  std::ostringstream os;
  os.precision(8);
  const double k = n > 0 ? 1.0 / n : 0.0;
  os << n << "," << loss * k << "," << traj * k << "," << score * k << "," << smooth * k << "," << safe * k << ","
     << goal * k << "," << acc * k << "," << ranking.top1_rate() << "," << ranking.top3_rate() << ","
     << ranking.mean_regret() << ",";
  if (ranking.checked > 0) os << ranking.safe_choice_rate() << "," << ranking.collision_choice_rate();
  else os << ",";
  return os.str();
}

const char* const kCsvHeader =
    "epoch,step,split,samples,loss,traj,score,smoothness,safety,goal,acceleration,top1,top3,regret,safe_choice,"
    "collision_choice,samples_per_s,elapsed_s";

Split split_samples(std::int64_t N, const TrainConfig& tc) {
  std::vector<std::int64_t> perm(static_cast<size_t>(N));
  std::iota(perm.begin(), perm.end(), 0);
  Rng rng(derive_seed(tc.seed, 7));
  for (std::int64_t i = N - 1; i > 0; --i) std::swap(perm[i], perm[rng.below(static_cast<std::uint64_t>(i + 1))]);
  const std::int64_t n_val = std::max<std::int64_t>(1, std::llround(N * tc.val_fraction));
  return {std::vector<std::int64_t>(perm.begin(), perm.begin() + n_val),
          std::vector<std::int64_t>(perm.begin() + n_val, perm.end())};
}

Averages evaluate_batches(model::PlannerNet& net, std::int64_t batches, const std::function<Batch(std::int64_t)>& make,
                          const model::ModelConfig& mc, const CostWeights& w) {
  torch::NoGradGuard no_grad;
  const bool training = net->is_training();
  net->eval();
  Averages a;
  for (std::int64_t i = 0; i < batches; ++i) {
    const Batch b = make(i);
    const model::NetOutput out = net->forward(b.depth, b.obs);
    const auto clearance = candidate_clearance(out.u, b.in, *b.esdf, mc.lattice, mc.limits);
    a.add(planner_loss(out.u, out.score, b.in, *b.esdf, mc.lattice, mc.limits, w), out.score,
          static_cast<int>(b.depth.size(0)), clearance);
  }
  net->train(training);
  return a;
}

Averages evaluate_on(model::PlannerNet& net, const Dataset& ds, const std::vector<std::int64_t>& samples,
                     const std::shared_ptr<const EsdfBank>& bank, const model::ModelConfig& mc, const TrainConfig& tc,
                     const CostWeights& w, const AugmentConfig& aug) {
  const std::int64_t n = static_cast<std::int64_t>(samples.size());
  const std::int64_t B = tc.batch_size;
  return evaluate_batches(net, (n + B - 1) / B, [&](std::int64_t i) {
    const int count = static_cast<int>(std::min<std::int64_t>(B, n - i * B));
    Batch b = make_batch(ds, samples, i * B, count, derive_seed(tc.seed, 999), mc, aug);
    b.esdf = bank;
    return b;
  }, mc, w);
}

}  // namespace saga::train::detail
