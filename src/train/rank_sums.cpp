#include "rank_sums.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>

namespace saga::train::detail {

void sum_over_ranks(Averages& a, Collective& col) {
  RankingCounts& r = a.ranking;
  auto t = torch::tensor({a.loss, a.traj, a.score, a.smooth, a.safe, a.goal, a.acc, static_cast<double>(a.n),
                          static_cast<double>(r.samples), static_cast<double>(r.top1), static_cast<double>(r.top3),
                          r.regret_sum, static_cast<double>(r.checked), static_cast<double>(r.safe_available),
                          static_cast<double>(r.safe_choice), static_cast<double>(r.collision_choice),
                          static_cast<double>(r.best_j_unsafe)},
                         torch::kFloat64);
  col.all_reduce_sum(t);
  const auto v = t.accessor<double, 1>();
  const auto count = [&](int i) { return static_cast<std::int64_t>(std::llround(v[i])); };
  a.loss = v[0], a.traj = v[1], a.score = v[2], a.smooth = v[3], a.safe = v[4], a.goal = v[5], a.acc = v[6];
  a.n = count(7);
  r.samples = count(8), r.top1 = count(9), r.top3 = count(10), r.regret_sum = v[11], r.checked = count(12);
  r.safe_available = count(13), r.safe_choice = count(14), r.collision_choice = count(15), r.best_j_unsafe = count(16);
}

std::string weights_digest(const model::PlannerNet& net) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bytes
  const auto eat = [&h](const torch::Tensor& t) {
    const auto c = t.contiguous();
    const auto* p = static_cast<const unsigned char*>(c.data_ptr());
    for (std::int64_t i = 0, n = c.numel() * static_cast<std::int64_t>(c.element_size()); i < n; ++i)
      h = (h ^ p[i]) * 1099511628211ull;
  };
  for (const auto& p : net->parameters()) eat(p);
  for (const auto& b : net->buffers()) eat(b);
  char text[24];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

void average_buffers_over_ranks(model::PlannerNet& net, Collective& col) {
  torch::NoGradGuard no_grad;
  for (auto& b : net->named_buffers()) {
    if (b.value().scalar_type() != torch::kFloat32) continue;  // num_batches_tracked: the same everywhere
    auto sum = b.value().to(torch::kFloat64);
    col.all_reduce_sum(sum);
    b.value().copy_(sum / col.world_size());
  }
}

}  // namespace saga::train::detail
